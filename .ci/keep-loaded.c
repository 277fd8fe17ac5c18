/* Preloaded by .ci/sanitizers into the sanitizer test runs: a dlclose() that keeps the library
 * mapped. The Vulkan loader unloads the driver (Mesa's lavapipe, libvulkan_lvp.so) and the
 * validation layer when the instance is destroyed, and then:
 *  - ASan/LSan: lavapipe keeps two 56-byte blocks it calloc'ed referenced only from its own
 *    globals; once it is unmapped LSan reports them as leaked from "<unknown module>", which no
 *    suppression can name. Kept mapped, they stay reachable, and a real leak in a library is
 *    reported with the library's name.
 *  - TSan: the called_from_lib suppressions of .ci/tsan.supp make TSan abort when their
 *    library is unloaded.
 * The project's code is in the executables, never dlclose()d, so nothing of it is hidden. */
int dlclose(void *handle) {
  (void)handle;
  return 0;
}
