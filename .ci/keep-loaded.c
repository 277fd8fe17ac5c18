/* Preloaded by .ci/sanitizers into the ASan runs only: dlclose() that keeps the library mapped.
 *
 * Why: the Vulkan loader unloads the ICD (Mesa's lavapipe, libvulkan_lvp.so) when the instance
 * is destroyed. lavapipe keeps two 56-byte blocks it callocs on first use referenced only from
 * its own globals; once it is unmapped LeakSanitizer sees them as leaked, allocated from
 * "<unknown module>", and no suppression can name a module that is gone. Kept mapped, those
 * blocks stay reachable, and any real leak in a library is reported with the library's name.
 * The project's code is in the executables, never dlclose()d, so its leaks are still found. */
int dlclose(void *handle) {
  (void)handle;
  return 0;
}
