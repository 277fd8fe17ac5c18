// Debian ships tinygltf as a shared library, built without coverage or ASan, so fuzz_gltf would
// be blind inside the parser. This compiles tinygltf's code into the target itself (the
// executable's definitions take precedence over the library's), instrumented like the rest.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
