#include "io/read_file.h"

#include "core/error.h"

#include <fstream>
#include <iterator>

namespace morphotex::io {

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the " + what);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": cannot read the " + what);
  return bytes;
}

} // namespace morphotex::io
