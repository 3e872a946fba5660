// tinyobjloader compiled into the fuzz harness: Debian's libtinyobjloader is built without
// coverage or sanitizers, so libFuzzer would not see its branches nor ASan/UBSan check it. The
// executable's definitions take precedence over the shared library's (same header, same ABI).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
