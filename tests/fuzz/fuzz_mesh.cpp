// libFuzzer harness for the mesh readers: the strict OFF and OBJ readers
// (MORPHOTEX_FUZZ_FORMAT off|obj) and the PLY/STL header checks followed by
// OpenMesh's readers (ply|stl), then the manifold check, as load_mesh does.
#include "core/error.h"
#include "io/mesh_io.h"
#include "io/text_mesh_readers.h"

#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#ifndef MORPHOTEX_FUZZ_FORMAT
#error "define MORPHOTEX_FUZZ_FORMAT"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string format = MORPHOTEX_FUZZ_FORMAT;
  try {
    if (format == "off") {
      (void)morphotex::io::read_off("fuzz.off", bytes);
    } else if (format == "obj") {
      (void)morphotex::io::read_obj("fuzz.obj", bytes);
    } else {
      // OpenMesh reads files: one per process, rewritten each run.
      static const std::string path = "/tmp/morphotex-fuzz-" + std::to_string(::getpid()) + "." + format;
      std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
      (void)morphotex::io::load_mesh(path);
    }
  } catch (const morphotex::Error&) {
    // A refusal with a message is the expected outcome for bad input.
  }
  return 0;
}
