#include "io/text_mesh_readers.h"

#include "core/error.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace morphotex::io {

namespace {

/// Coordinates beyond this overflow the squared lengths the solver forms.
constexpr double kMaxCoordinate = 1e100;

/// The lines of a text, numbered from 1, with `#` comments cut off.
class Lines {
public:
  explicit Lines(std::string_view text) : text_(text) {}

  /// The next line, comment removed; false at the end of the text.
  bool next(std::string_view& line) {
    if (at_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', at_);
    line = text_.substr(at_, end == std::string_view::npos ? std::string_view::npos : end - at_);
    at_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++number_;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    return true;
  }
  [[nodiscard]] int number() const { return number_; }

private:
  std::string_view text_;
  std::size_t at_ = 0;
  int number_ = 0;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Splits a line into words at white space.
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

/// Parses the whole word as a finite number, or says why not.
const char* parse_number(std::string_view word, double& value) {
  if (word.size() > 1 && word[0] == '+') word.remove_prefix(1);
  const char* end = word.data() + word.size();
  const auto [ptr, error] = std::from_chars(word.data(), end, value);
  if (error == std::errc::result_out_of_range) return "is out of range";
  if (error != std::errc() || ptr != end) return "is not a number";
  if (!std::isfinite(value)) return "is not a finite number";
  if (std::abs(value) > kMaxCoordinate) return "is too large (at most 1e100)";
  return nullptr;
}

const char* parse_integer(std::string_view word, std::int64_t& value) {
  if (word.size() > 1 && word[0] == '+') word.remove_prefix(1);
  const char* end = word.data() + word.size();
  const auto [ptr, error] = std::from_chars(word.data(), end, value);
  if (error == std::errc::result_out_of_range) return "is out of range";
  if (error != std::errc() || ptr != end) return "is not an integer";
  return nullptr;
}

[[noreturn]] void refuse(const std::string& path, int line, const std::string& what) {
  throw InputError(path + ": line " + std::to_string(line) + ": " + what);
}

std::string quoted(std::string_view word) {
  constexpr std::size_t kShown = 40;
  std::string out(1, '\'');
  out.append(word.substr(0, kShown));
  out.append(word.size() > kShown ? "...'" : "'");
  return out;
}

/// One vertex from the first three words.
Eigen::Vector3d point_of(const std::string& path, int line, const std::vector<std::string_view>& w, std::size_t first,
                         std::size_t vertex) {
  if (w.size() < first + 3)
    refuse(path, line, "vertex " + std::to_string(vertex) + " has " + std::to_string(w.size() - first) +
                           " coordinates, needs 3");
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k)
    if (const char* why = parse_number(w[first + k], p(k)))
      refuse(path, line, "vertex " + std::to_string(vertex) + ": " + quoted(w[first + k]) + " " + why);
  return p;
}

} // namespace

PolygonSoup read_off(const std::string& path, std::string_view text) {
  Lines lines(text);
  std::string_view line;
  std::vector<std::string_view> w;
  const auto next_words = [&]() {
    while (lines.next(line)) {
      w = words(line);
      if (!w.empty()) return true;
    }
    return false;
  };
  if (!next_words()) throw InputError(path + ": the file is empty");

  // The keyword: [ST][C][N][4][n]OFF; the counts may follow on the same line.
  const std::string_view keyword = w[0];
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
    refuse(path, lines.number(), "expected the OFF keyword, found " + quoted(keyword));
  const std::string_view prefix = keyword.substr(0, keyword.size() - 3);
  if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos)
    refuse(path, lines.number(), quoted(keyword) + ": only 3D OFF files are supported");
  for (char c : prefix)
    if (!std::strchr("STCN", c)) refuse(path, lines.number(), "unknown OFF keyword " + quoted(keyword));
  std::size_t first = 1;
  if (w.size() > 1 && w[1] == "BINARY") refuse(path, lines.number(), "binary OFF files are not supported");
  if (w.size() == 1) {
    if (!next_words()) throw InputError(path + ": the file ends before the vertex and face counts");
    first = 0;
  }
  const int count_line = lines.number();
  if (w.size() < first + 2)
    refuse(path, count_line, "expected the vertex, face and edge counts after " + quoted(keyword));
  std::int64_t nv = 0, nf = 0;
  if (const char* why = parse_integer(w[first], nv)) refuse(path, count_line, "vertex count " + quoted(w[first]) + " " + why);
  if (const char* why = parse_integer(w[first + 1], nf))
    refuse(path, count_line, "face count " + quoted(w[first + 1]) + " " + why);
  if (nv < 0 || nf < 0) refuse(path, count_line, "negative vertex or face count");
  if (nv > std::numeric_limits<int>::max() || nf > std::numeric_limits<int>::max())
    refuse(path, count_line, "the header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                                 " faces, more than the 2^31 a mesh may have");
  // Reserve no more than the file can hold (the shortest vertex line is
  // "0 0 0\n", the shortest face "3 0 0 0\n"): a 50-byte file claiming 2e9
  // vertices is refused where it ends, having reserved nothing.
  PolygonSoup soup;
  soup.points.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(nv, text.size() / 6)));
  for (std::int64_t v = 0; v < nv; ++v) {
    if (!next_words())
      throw InputError(path + ": the file ends after " + std::to_string(v) + " of the header's " + std::to_string(nv) +
                       " vertices");
    soup.points.push_back(point_of(path, lines.number(), w, 0, static_cast<std::size_t>(v)));
  }
  soup.faces.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(nf, text.size() / 8)));
  for (std::int64_t f = 0; f < nf; ++f) {
    if (!next_words())
      throw InputError(path + ": the file ends after " + std::to_string(f) + " of the header's " + std::to_string(nf) +
                       " faces");
    const int at = lines.number();
    std::int64_t n = 0;
    if (const char* why = parse_integer(w[0], n))
      refuse(path, at, "face " + std::to_string(f) + ": corner count " + quoted(w[0]) + " " + why);
    if (n < 3) refuse(path, at, "face " + std::to_string(f) + " has " + std::to_string(n) + " corners, needs 3");
    if (static_cast<std::int64_t>(w.size()) - 1 < n)
      refuse(path, at, "face " + std::to_string(f) + " lists " + std::to_string(w.size() - 1) + " of its " +
                           std::to_string(n) + " corners");
    std::vector<int> face(static_cast<std::size_t>(n));
    for (std::int64_t k = 0; k < n; ++k) {
      std::int64_t index = 0;
      if (const char* why = parse_integer(w[k + 1], index))
        refuse(path, at, "face " + std::to_string(f) + ": vertex index " + quoted(w[k + 1]) + " " + why);
      if (index < 0 || index >= nv)
        refuse(path, at, "face " + std::to_string(f) + " refers to vertex " + std::to_string(index) +
                             ", out of range (" + std::to_string(nv) + " vertices)");
      face[k] = static_cast<int>(index);
    }
    soup.faces.push_back(std::move(face)); // words after the corners are the face's colour
  }
  if (next_words())
    refuse(path, lines.number(), "more data after the header's " + std::to_string(nv) + " vertices and " +
                                     std::to_string(nf) + " faces (is a count in the header wrong?)");
  return soup;
}

PolygonSoup read_obj(const std::string& path, std::string_view text) {
  Lines lines(text);
  std::string_view line;
  PolygonSoup soup;
  struct PendingFace {
    std::vector<std::int64_t> corners;
    int line;
  };
  std::vector<PendingFace> pending; // indices resolved at the end: a face may name later vertices
  while (lines.next(line)) {
    const std::vector<std::string_view> w = words(line);
    if (w.empty()) continue;
    if (w[0] == "v") {
      soup.points.push_back(point_of(path, lines.number(), w, 1, soup.points.size()));
    } else if (w[0] == "f") {
      if (w.size() < 4)
        refuse(path, lines.number(), "face " + std::to_string(pending.size()) + " has " + std::to_string(w.size() - 1) +
                                         " corners, needs 3");
      PendingFace face{{}, lines.number()};
      for (std::size_t k = 1; k < w.size(); ++k) {
        const std::string_view corner = w[k].substr(0, w[k].find('/')); // v, v/vt, v/vt/vn, v//vn
        std::int64_t index = 0;
        if (const char* why = parse_integer(corner, index))
          refuse(path, lines.number(), "face " + std::to_string(pending.size()) + ": vertex " + quoted(w[k]) + " " + why);
        if (index == 0) refuse(path, lines.number(), "face " + std::to_string(pending.size()) + ": vertex index 0 (OBJ counts from 1)");
        // Negative indices count back from the vertices read so far.
        if (index < 0) index += static_cast<std::int64_t>(soup.points.size()); // -1: the last one
        else index -= 1;
        face.corners.push_back(index < 0 ? std::numeric_limits<std::int64_t>::min() : index);
      }
      pending.push_back(std::move(face));
    }
  }
  const auto nv = static_cast<std::int64_t>(soup.points.size());
  soup.faces.reserve(pending.size());
  for (std::size_t f = 0; f < pending.size(); ++f) {
    std::vector<int> face;
    for (std::int64_t index : pending[f].corners) {
      if (index < 0 || index >= nv)
        refuse(path, pending[f].line, "face " + std::to_string(f) + " refers to a vertex out of range (" +
                                          std::to_string(nv) + " vertices)");
      face.push_back(static_cast<int>(index));
    }
    soup.faces.push_back(std::move(face));
  }
  return soup;
}

namespace {

/// Bytes of a PLY scalar type, 0 if unknown.
int ply_type_size(std::string_view type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

} // namespace

void check_ply(const std::string& path, std::string_view bytes) {
  // The header ends at the first line that is exactly "end_header": OpenMesh
  // reads on through the binary data as header otherwise.
  std::size_t end = std::string_view::npos, body = std::string_view::npos;
  for (std::size_t at = bytes.find("\nend_header"); at != std::string_view::npos;
       at = bytes.find("\nend_header", at + 1)) {
    const std::size_t after = at + 11;
    if (after < bytes.size() && (bytes[after] == '\n' || (bytes[after] == '\r' && after + 1 < bytes.size() &&
                                                          bytes[after + 1] == '\n'))) {
      end = at + 1;
      body = bytes[after] == '\n' ? after : after + 1;
      break;
    }
  }
  if (bytes.substr(0, 3) != "ply" || end == std::string_view::npos)
    throw InputError(path + ": not a PLY file (no 'ply' ... 'end_header' header)");
  const std::size_t body_size = body == std::string_view::npos ? 0 : bytes.size() - body - 1;
  Lines lines(bytes.substr(0, end));
  std::string_view line;
  bool ascii = false;
  struct Property {
    bool list = false;
    std::string count_type, item_type; // item_type alone for a scalar
  };
  struct Element {
    std::string name;
    std::int64_t count = 0;
    std::uint64_t min_bytes = 0; // the least one element takes in the body
    int line = 0;
    std::vector<Property> properties;
  };
  std::vector<Element> elements;
  // OpenMesh's reader trusts the header's grammar (a property before any
  // element crashes it): every line is checked here first.
  bool has_format = false;
  if (!lines.next(line) || words(line) != std::vector<std::string_view>{"ply"})
    throw InputError(path + ": not a PLY file (its first line is not 'ply')");
  while (lines.next(line)) {
    const auto w = words(line);
    const int at = lines.number();
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (has_format || w.size() != 3 || w[2] != "1.0" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        refuse(path, at, "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      has_format = true;
      ascii = w[1] == "ascii";
    } else if (w[0] == "element") {
      if (!has_format) refuse(path, at, "an element before the format line");
      Element e{w.size() > 1 ? std::string(w[1]) : "", 0, 0, at, {}};
      if (w.size() != 3 || parse_integer(w[2], e.count) || e.count < 0)
        refuse(path, at, "expected 'element NAME COUNT'");
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) refuse(path, at, "a property before any element");
      // A list takes at least its count; a scalar its size (ASCII: a digit and a space).
      const bool list = w.size() > 1 && w[1] == "list";
      if (list ? (w.size() != 5 || !ply_type_size(w[2]) || !ply_type_size(w[3]) || w[2] == "float" ||
                  w[2] == "double" || w[2] == "float32" || w[2] == "float64")
               : (w.size() != 3 || !ply_type_size(w[1])))
        refuse(path, at, "expected 'property TYPE NAME' or 'property list COUNT_TYPE INDEX_TYPE NAME'");
      elements.back().min_bytes += ascii ? 2 : static_cast<std::uint64_t>(ply_type_size(list ? w[2] : w[1]));
      elements.back().properties.push_back(
          list ? Property{true, std::string(w[2]), std::string(w[3])} : Property{false, "", std::string(w[1])});
    } else {
      refuse(path, at, "unknown header line " + quoted(w[0]));
    }
  }
  if (!has_format) throw InputError(path + ": the PLY header has no format line");
  std::uint64_t needed = 0;
  for (const auto& e : elements) {
    const std::uint64_t count = static_cast<std::uint64_t>(e.count);
    if (e.min_bytes > 0 && count > (std::numeric_limits<std::uint64_t>::max() - needed) / e.min_bytes)
      needed = std::numeric_limits<std::uint64_t>::max();
    else
      needed += count * e.min_bytes;
    if (needed > body_size || count > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      refuse(path, e.line, "the header declares " + std::to_string(e.count) + " " + e.name +
                               " elements, more than the file's " + std::to_string(body_size) + " bytes of data hold");
  }
  // The body, walked element by element without decoding it: OpenMesh's
  // readers follow a list count wherever it points (an ASCII count of 4e13
  // reserves gigabytes) and read garbage after a number they cannot parse.
  constexpr std::int64_t kMaxListLength = 1 << 16;
  const int header_lines = lines.number() + 1;
  if (ascii) {
    Lines data(body == std::string_view::npos ? std::string_view() : bytes.substr(body + 1));
    const auto next_words = [&](std::vector<std::string_view>& w) {
      while (data.next(line))
        if (!(w = words(line)).empty()) return true;
      return false;
    };
    std::vector<std::string_view> w;
    for (const Element& e : elements)
      for (std::int64_t n = 0; n < e.count; ++n) {
        if (!next_words(w))
          throw InputError(path + ": the file ends after " + std::to_string(n) + " of the header's " +
                           std::to_string(e.count) + " " + e.name + " elements");
        const int at = header_lines + data.number();
        std::size_t k = 0;
        for (const Property& p : e.properties) {
          if (p.list) {
            std::int64_t c = 0;
            if (k >= w.size() || parse_integer(w[k], c) || c < 0 || c > kMaxListLength ||
                static_cast<std::size_t>(c) > w.size() - k - 1)
              refuse(path, at, e.name + " " + std::to_string(n) + ": a bad list length");
            ++k;
            for (std::int64_t i = 0; i < c; ++i, ++k) {
              double value = 0;
              if (const char* why = parse_number(w[k], value)) refuse(path, at, quoted(w[k]) + " " + why);
            }
          } else {
            double value = 0;
            if (k >= w.size()) refuse(path, at, e.name + " " + std::to_string(n) + " has too few values");
            if (const char* why = parse_number(w[k], value)) refuse(path, at, quoted(w[k]) + " " + why);
            ++k;
          }
        }
        if (k != w.size())
          refuse(path, at, e.name + " " + std::to_string(n) + " has " + std::to_string(w.size()) +
                               " values, its properties take " + std::to_string(k));
      }
    if (next_words(w)) refuse(path, header_lines + data.number(), "more data after the header's elements");
    return;
  }
  const bool big_endian = bytes.substr(0, end).find("binary_big_endian") != std::string_view::npos;
  std::uint64_t at = body + 1;
  const auto read_count = [&](const std::string& type) -> std::int64_t {
    const int size = ply_type_size(type);
    if (at + size > bytes.size()) return -1;
    std::uint64_t u = 0;
    for (int b = 0; b < size; ++b) {
      const std::uint64_t byte = static_cast<std::uint8_t>(bytes[at + (big_endian ? b : size - 1 - b)]);
      u = u << 8 | byte;
    }
    at += size;
    const bool is_signed = type == "char" || type == "short" || type == "int" || type == "int8" || type == "int16" ||
                           type == "int32";
    if (is_signed && size < 8 && (u >> (8 * size - 1)) & 1) return -1; // negative
    return static_cast<std::int64_t>(u);
  };
  for (const Element& e : elements)
    for (std::int64_t n = 0; n < e.count; ++n)
      for (const Property& p : e.properties) {
        if (p.list) {
          const std::int64_t c = read_count(p.count_type);
          if (c < 0 || c > kMaxListLength)
            throw InputError(path + ": " + e.name + " " + std::to_string(n) + ": a bad list length");
          at += static_cast<std::uint64_t>(c) * ply_type_size(p.item_type);
        } else {
          at += ply_type_size(p.item_type);
        }
        if (at > bytes.size())
          throw InputError(path + ": the file ends inside " + e.name + " " + std::to_string(n) + " of " +
                           std::to_string(e.count));
      }
}

void check_stl(const std::string& path, std::string_view bytes) {
  const bool starts_solid = bytes.substr(0, 5) == "solid";
  if (bytes.size() >= 84) {
    const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
    const std::uint64_t triangles = b[80] | b[81] << 8 | b[82] << 16 | static_cast<std::uint64_t>(b[83]) << 24;
    const std::uint64_t needed = 84 + 50 * triangles;
    if (needed == bytes.size()) {
      if (triangles == 0) throw InputError(path + ": the STL file has no triangles");
      return; // binary, complete
    }
    if (starts_solid && bytes.find("facet") != std::string_view::npos) return; // ASCII
    throw InputError(path + ": the binary STL file declares " + std::to_string(triangles) + " triangles (" +
                     std::to_string(needed) + " bytes) but has " + std::to_string(bytes.size()) + " bytes");
  }
  if (starts_solid && bytes.find("facet") != std::string_view::npos) return;
  throw InputError(path + ": the STL file is cut short (" + std::to_string(bytes.size()) + " bytes, no triangles)");
}

} // namespace morphotex::io
