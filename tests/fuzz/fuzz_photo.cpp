// libFuzzer harness for the photo decoders: header checks, then stb_image,
// then the subject-colour bleed for photos with alpha (load_image's path).
#include "core/error.h"
#include "io/image.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const morphotex::io::Image image =
        morphotex::io::decode_image("fuzz", std::string(reinterpret_cast<const char*>(data), size));
    if (image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4) __builtin_trap();
  } catch (const morphotex::Error&) {
  }
  return 0;
}
