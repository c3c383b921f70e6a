#pragma once

#include <string>

namespace morphotex::io {

/// The whole file's bytes.
/// \param what what the file is, for the message ("photo", "mesh", "scene file")
/// \throw IoError "PATH: cannot open the WHAT" or "cannot read the WHAT"
[[nodiscard]] std::string read_file(const std::string& path, const std::string& what);

} // namespace morphotex::io
