// npz.cpp — .npy (format versions 1-3) and .npz (stored or deflated zip members) with libzip.
//   npy header · npy parse/serialize · conversions · zip read/write
// A member is read header first: its shape must account for exactly the member's declared size,
// within flow/io/limits.h, before a byte of data is inflated (a zip bomb is refused unopened).
#include "flow/io/npz.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"
#include "flow/io/limits.h"

#include <zip.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <type_traits>

namespace flow {
namespace {

constexpr char kMagic[] = "\x93NUMPY";

int item_size(const std::string& dtype) {
  if (dtype == "<f4" || dtype == "<i4") return 4;
  if (dtype == "<f8" || dtype == "<i8") return 8;
  if (dtype == "|u1" || dtype == "|b1") return 1;
  return 0;
}

// ---------------------------------------------------------------- npy header
// The header is a Python dict literal: {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
struct HeaderParser {
  std::string_view s;
  const std::string& where;
  size_t i = 0;

  Error error(const std::string& what) const { return Error(where + ": bad npy header: " + what); }
  void space() {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\n' || s[i] == '\t')) ++i;
  }
  bool accept(char c) {
    space();
    if (i < s.size() && s[i] == c) {
      ++i;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!accept(c)) throw error(std::string("expected '") + c + "'");
  }
  std::string quoted() {
    space();
    if (i >= s.size() || (s[i] != '\'' && s[i] != '"')) throw error("expected a quoted string");
    const char q = s[i++];
    const size_t end = s.find(q, i);
    if (end == std::string_view::npos) throw error("unterminated string");
    if (end - i > limits::kMaxNameBytes) throw error("string " + quote_input(s.substr(i, end - i)) + " is too long");
    std::string out(s.substr(i, end - i));
    i = end + 1;
    return out;
  }
  bool boolean() {
    space();
    if (s.substr(i, 4) == "True") {
      i += 4;
      return true;
    }
    if (s.substr(i, 5) == "False") {
      i += 5;
      return false;
    }
    throw error("expected True or False");
  }
  std::vector<int64_t> shape() {
    expect('(');
    std::vector<int64_t> dims;
    while (!accept(')')) {
      if (dims.size() >= size_t(limits::kMaxRank))
        throw error("more than " + std::to_string(limits::kMaxRank) + " dimensions");
      space();
      int64_t v = 0;
      bool any = false;
      while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
        if (v > (int64_t(1) << 50)) throw error("dimension too large");
        v = v * 10 + (s[i++] - '0');
        any = true;
      }
      if (s.substr(i, 1) == "L") ++i;  // Python 2 longs
      if (!any) throw error("expected a dimension");
      dims.push_back(v);
      if (!accept(',')) {
        expect(')');
        break;
      }
    }
    return dims;
  }
};

void parse_header(std::string_view text, const std::string& where, NpyArray& array) {
  HeaderParser p{text, where};
  bool have_descr = false, have_order = false, have_shape = false;
  p.expect('{');
  while (!p.accept('}')) {
    const std::string key = p.quoted();
    p.expect(':');
    if (key == "descr") {
      array.dtype = p.quoted();
      have_descr = true;
    } else if (key == "fortran_order") {
      if (p.boolean()) throw Error(where + ": fortran-order arrays are not supported (save in C order)");
      have_order = true;
    } else if (key == "shape") {
      array.shape = p.shape();
      have_shape = true;
    } else
      throw p.error("unknown key " + quote_input(key));
    if (!p.accept(',')) {
      p.expect('}');
      break;
    }
  }
  if (!have_descr || !have_order || !have_shape) throw p.error("needs descr, fortran_order and shape");
  if (array.dtype == "<u1") array.dtype = "|u1";
  if (array.dtype == "<b1") array.dtype = "|b1";
  if (item_size(array.dtype) == 0)
    throw Error(where + ": unsupported dtype " + quote_input(array.dtype) + " (need <f4 <f8 <i4 <i8 |u1 |b1)");
}

template <typename T>
T read_le(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // the supported platforms are little-endian, as the data
  return v;
}

template <typename Out>
std::vector<Out> convert(const NpyArray& a, const std::string& where) {
  const int64_t n = a.size();
  std::vector<Out> out(static_cast<size_t>(n));
  const uint8_t* p = a.bytes.data();
  auto each = [&](auto tag) {
    using In = decltype(tag);
    if (a.bytes.size() != size_t(n) * sizeof(In)) throw Error(where + ": byte count does not match the shape");
    for (int64_t k = 0; k < n; ++k) {
      const In v = read_le<In>(p + k * sizeof(In));
      // A float that no integer holds (NaN, 1e300) cannot become one: converting it is undefined.
      if constexpr (std::is_integral_v<Out> && std::is_floating_point_v<In>)
        if (!(v >= -9.2e18 && v <= 9.2e18))
          throw Error(where + ": value " + number_text(double(v)) + " at element " + std::to_string(k) +
                      " is not an integer");
      out[k] = static_cast<Out>(v);
    }
  };
  if (a.dtype == "<f4")
    each(float{});
  else if (a.dtype == "<f8")
    each(double{});
  else if (a.dtype == "<i4")
    each(int32_t{});
  else if (a.dtype == "<i8")
    each(int64_t{});
  else if (a.dtype == "|u1" || a.dtype == "|b1")
    each(uint8_t{});
  else
    throw Error(where + ": dtype " + quote_input(a.dtype) + " is not numeric");
  return out;
}

NpyArray make_array(std::string dtype, std::vector<int64_t> shape, const void* data) {
  NpyArray a;
  a.dtype = std::move(dtype);
  a.shape = std::move(shape);
  a.bytes.resize(static_cast<size_t>(a.size() * item_size(a.dtype)));
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};

}  // namespace

int64_t NpyArray::size() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

// ---------------------------------------------------------------- npy parse/serialize
namespace {

// The magic, version and header length at the start of a .npy; returns where the header starts
// and its length. `available` is how many bytes the file has in all.
std::pair<size_t, size_t> npy_preamble(const uint8_t* p, size_t n, uint64_t available, const std::string& where) {
  if (n < 10 || std::memcmp(p, kMagic, 6) != 0) throw Error(where + ": not an npy array (bad magic)");
  size_t header_len = 0, header_start = 0;
  if (p[6] == 1) {
    header_len = read_le<uint16_t>(p + 8);
    header_start = 10;
  } else if (p[6] == 2 || p[6] == 3) {
    if (n < 12) throw Error(where + ": truncated npy header");
    header_len = read_le<uint32_t>(p + 8);
    header_start = 12;
  } else
    throw Error(where + ": unsupported npy format version " + std::to_string(p[6]));
  if (header_len > available - header_start) throw Error(where + ": truncated npy header");
  if (header_len > limits::kMaxNpyHeaderBytes)
    throw Error(where + ": npy header of " + std::to_string(header_len) + " bytes is over the limit of " +
                std::to_string(limits::kMaxNpyHeaderBytes));
  return {header_start, header_len};
}

// Bytes of data the header's shape and dtype need, within limits::kMaxMemberBytes.
uint64_t npy_data_bytes(const NpyArray& array, const std::string& where) {
  uint64_t count = 1;
  for (int64_t d : array.shape) {
    if (d < 0 || (d > 0 && count > (uint64_t(1) << 40) / uint64_t(d))) throw Error(where + ": absurd shape");
    count *= uint64_t(d);
  }
  const uint64_t bytes = count * uint64_t(item_size(array.dtype));
  if (bytes > limits::kMaxMemberBytes)
    throw Error(where + ": shape needs " + std::to_string(bytes) + " bytes, over the limit of " +
                std::to_string(limits::kMaxMemberBytes) + " per array");
  return bytes;
}

}  // namespace

NpyArray parse_npy(const std::vector<uint8_t>& file, const std::string& where) {
  const auto [header_start, header_len] = npy_preamble(file.data(), file.size(), file.size(), where);
  NpyArray array;
  const std::string_view header(reinterpret_cast<const char*>(&file[header_start]), header_len);
  parse_header(header, where, array);
  const size_t data_start = header_start + header_len;
  const uint64_t expected = npy_data_bytes(array, where);
  if (expected != file.size() - data_start)
    throw Error(where + ": shape needs " + std::to_string(expected) + " bytes of data, the file has " +
                std::to_string(file.size() - data_start));
  array.bytes.assign(file.begin() + data_start, file.end());
  return array;
}

std::vector<uint8_t> serialize_npy(const NpyArray& array) {
  // Python's tuple spelling: (), (3,), (3, 4).
  std::string shape;
  for (size_t k = 0; k < array.shape.size(); ++k) shape += (k ? ", " : "") + std::to_string(array.shape[k]);
  if (array.shape.size() == 1) shape += ",";
  std::string dict = "{'descr': '" + array.dtype + "', 'fortran_order': False, 'shape': (" + shape + ")";
  dict += ", }";
  // Pad so that the data starts on a 64-byte boundary; the header ends with '\n'.
  const size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::vector<uint8_t> out(10 + dict.size() + array.bytes.size());
  std::memcpy(out.data(), kMagic, 6);
  out[6] = 1;  // format version 1.0: a 16-bit header length
  out[7] = 0;
  out[8] = static_cast<uint8_t>(dict.size() & 0xff);
  out[9] = static_cast<uint8_t>(dict.size() >> 8);
  std::memcpy(out.data() + 10, dict.data(), dict.size());
  if (!array.bytes.empty()) std::memcpy(out.data() + 10 + dict.size(), array.bytes.data(), array.bytes.size());
  return out;
}

// ---------------------------------------------------------------- conversions
std::vector<float> npy_to_floats(const NpyArray& array, const std::string& where) {
  return convert<float>(array, where);
}
std::vector<int64_t> npy_to_ints(const NpyArray& array, const std::string& where) {
  return convert<int64_t>(array, where);
}
NpyArray npy_from_floats(std::vector<int64_t> shape, const float* data) {
  return make_array("<f4", std::move(shape), data);
}
NpyArray npy_from_ints(std::vector<int64_t> shape, const int64_t* data) {
  return make_array("<i8", std::move(shape), data);
}
NpyArray npy_from_int32(std::vector<int64_t> shape, const int32_t* data) {
  return make_array("<i4", std::move(shape), data);
}
NpyArray npy_from_bytes(const std::string& bytes) {
  return make_array("|u1", {static_cast<int64_t>(bytes.size())}, bytes.data());
}

const NpyArray& npz_get(const NpzArchive& archive, const std::string& name, const std::string& path) {
  const auto it = archive.find(name);
  if (it == archive.end()) throw Error(path + ": missing array '" + name + "'");
  return it->second;
}

// ---------------------------------------------------------------- zip read/write
namespace {

using ZipFile = std::unique_ptr<zip_file_t, int (*)(zip_file_t*)>;

void read_exactly(zip_file_t* file, uint8_t* out, uint64_t n, const std::string& where) {
  uint64_t got = 0;
  while (got < n) {
    const zip_int64_t r = zip_fread(file, out + got, n - got);
    if (r < 0) throw Error(where + ": corrupt member: " + library_text(zip_file_strerror(file)));
    if (r == 0)
      throw Error(where + ": truncated member: " + std::to_string(got) + " of " + std::to_string(n) + " bytes");
    got += uint64_t(r);
  }
}

// The compressed size of a member, bounded by the archive's: the directory's own figure may lie.
uint64_t compressed_size(const zip_stat_t& st, uint64_t archive_bytes) {
  return std::min<uint64_t>(archive_bytes, st.valid & ZIP_STAT_COMP_SIZE ? st.comp_size : archive_bytes);
}

// One member's budget from the directory: its declared size, and its inflate ratio when large.
void check_member_budget(const zip_stat_t& st, uint64_t archive_bytes, const std::string& where) {
  const uint64_t declared = st.size, compressed = compressed_size(st, archive_bytes);
  if (declared > limits::kMaxMemberBytes)
    throw Error(where + ": declares " + std::to_string(declared) + " bytes, over the limit of " +
                std::to_string(limits::kMaxMemberBytes) + " per member");
  if (declared > limits::kRatioCheckBytes && declared / limits::kMaxInflateRatio > compressed)
    throw Error(where + ": declares " + std::to_string(declared) + " bytes from " + std::to_string(compressed) +
                " compressed, over the limit of " + std::to_string(limits::kMaxInflateRatio) + ":1 (a zip bomb?)");
}

// The member's name for messages: "<path>: <name>", quoted and cut when long.
std::string member_where(const std::string& path, const std::string& name) {
  return path + ": " + (name.size() <= kMaxQuotedBytes ? escape_bytes(name) : quote_input(name));
}

// One .npy member, its budget checked already: the header, then exactly the data it declares.
NpyArray read_member(zip_t* zip, zip_int64_t index, const zip_stat_t& st, const std::string& where) {
  const uint64_t declared = st.size;  // within the member's budget (budget_archive)
  ZipFile file(zip_fopen_index(zip, index, 0), zip_fclose);
  if (!file) throw Error(where + ": cannot open member: " + library_text(zip_strerror(zip)));

  uint8_t preamble[12];  // magic, version, header length (2 bytes in version 1, 4 in versions 2-3)
  size_t have = size_t(std::min<uint64_t>(declared, 10));
  read_exactly(file.get(), preamble, have, where);
  if (have == 10 && (preamble[6] == 2 || preamble[6] == 3) && declared >= 12) {
    read_exactly(file.get(), preamble + 10, 2, where);
    have = 12;
  }
  const auto [header_start, header_len] = npy_preamble(preamble, have, declared, where);
  std::string header(header_len, '\0');
  read_exactly(file.get(), reinterpret_cast<uint8_t*>(header.data()), header_len, where);
  NpyArray array;
  parse_header(header, where, array);
  const uint64_t expected = npy_data_bytes(array, where);
  if (expected != declared - header_start - header_len)
    throw Error(where + ": shape needs " + std::to_string(expected) + " bytes of data, the member declares " +
                std::to_string(declared - header_start - header_len));

  array.bytes.resize(size_t(expected));
  read_exactly(file.get(), array.bytes.data(), expected, where);
  char extra;  // reading past the end checks the CRC, and that nothing inflates past the declared size
  const zip_int64_t more = zip_fread(file.get(), &extra, 1);
  if (more < 0) throw Error(where + ": corrupt member: " + library_text(zip_file_strerror(file.get())));
  if (more > 0) throw Error(where + ": inflates past its declared " + std::to_string(declared) + " bytes");
  return array;
}

// The directory's figures for every member, and the archive's budget over all of them
// (limits.h), before a byte is inflated.
std::vector<zip_stat_t> budget_archive(zip_t* zip, uint64_t archive_bytes, const std::string& path) {
  const zip_int64_t entries = zip_get_num_entries(zip, 0);
  if (entries > limits::kMaxArchiveMembers)
    throw file_error(
        path, 0,
        "has " + std::to_string(entries) + " members, over the limit of " + std::to_string(limits::kMaxArchiveMembers));
  std::vector<zip_stat_t> members(size_t(std::max<zip_int64_t>(entries, 0)));
  uint64_t total = 0, compressed = 0;
  for (zip_int64_t k = 0; k < entries; ++k) {
    zip_stat_t& st = members[size_t(k)];
    if (zip_stat_index(zip, k, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE) || !(st.valid & ZIP_STAT_NAME))
      throw file_error(path, 0, "cannot read the archive directory");
    for (zip_int64_t j = 0; j < k; ++j)
      if (std::strcmp(members[size_t(j)].name, st.name) == 0)
        throw file_error(path, 0, "member " + quote_input(st.name) + " appears twice (two members of the same name)");
    check_member_budget(st, archive_bytes, member_where(path, st.name));
    total += st.size;  // at most kMaxArchiveMembers of at most kMaxMemberBytes each: no overflow
    compressed += compressed_size(st, archive_bytes);
  }
  compressed = std::min(compressed, archive_bytes);
  if (total > limits::kMaxArchiveBytes)
    throw file_error(path, 0,
                     "members declare " + std::to_string(total) + " bytes in all, over the limit of " +
                         std::to_string(limits::kMaxArchiveBytes));
  if (total > limits::kRatioCheckBytes && total / limits::kMaxInflateRatio > compressed)
    throw file_error(path, 0,
                     "members declare " + std::to_string(total) + " bytes in all from " + std::to_string(compressed) +
                         " compressed, over the limit of " + std::to_string(limits::kMaxInflateRatio) +
                         ":1 (a zip bomb?)");
  return members;
}

NpzArchive read_archive(zip_t* zip, uint64_t archive_bytes, const std::string& path) {
  NpzArchive archive;
  const std::vector<zip_stat_t> members = budget_archive(zip, archive_bytes, path);
  for (size_t k = 0; k < members.size(); ++k) {
    const zip_stat_t& st = members[k];
    std::string name = st.name;
    const std::string where = member_where(path, name);
    if (name.size() > limits::kMaxNameBytes) throw Error(where + ": member name too long");
    if (name.size() < 5 || name.compare(name.size() - 4, 4, ".npy") != 0) throw Error(where + ": not an .npy member");
    NpyArray array = read_member(zip, zip_int64_t(k), st, where);
    name.resize(name.size() - 4);
    archive[name] = std::move(array);
  }
  return archive;
}

// Why libzip would not open an archive, in our words where its own mislead ("File already exists"
// is libzip's code for two members of one name).
std::string zip_error_text(zip_error_t* error) {
  if (zip_error_code_zip(error) == ZIP_ER_EXISTS) return "two members have the same name";
  return library_text(zip_error_strerror(error));
}

std::string zip_code_text(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  const std::string why = zip_error_text(&error);
  zip_error_fini(&error);
  return why;
}

}  // namespace

NpzArchive read_npz(const std::string& path) {
  int code = 0;
  std::unique_ptr<zip_t, ZipCloser> zip(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code));
  if (!zip) throw file_error(path, 0, "not a readable npz archive: " + zip_code_text(code));
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  return read_archive(zip.get(), ec ? std::numeric_limits<uint64_t>::max() : uint64_t(size), path);
}

NpzArchive read_npz_bytes(const std::string& bytes, const std::string& path) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  std::unique_ptr<zip_t, ZipCloser> zip(source ? zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error)
                                               : nullptr);
  if (!zip) {
    if (source) zip_source_free(source);
    const std::string why = zip_error_text(&error);
    zip_error_fini(&error);
    throw file_error(path, 0, "not a readable npz archive: " + why);
  }
  zip_error_fini(&error);
  return read_archive(zip.get(), bytes.size(), path);
}

void write_npz(const std::string& path, const NpzArchive& archive) {
  const std::string tmp = temporary_path_for(path);
  int code = 0;
  zip_t* zip = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (!zip) throw file_error(path, 0, "cannot create the archive: " + zip_code_text(code));
  std::vector<std::vector<uint8_t>> members;  // must outlive zip_close, which does the writing
  members.reserve(archive.size());
  for (const auto& [name, array] : archive) {
    members.push_back(serialize_npy(array));
    zip_source_t* source = zip_source_buffer(zip, members.back().data(), members.back().size(), 0);
    const zip_int64_t index = source ? zip_file_add(zip, (name + ".npy").c_str(), source, ZIP_FL_OVERWRITE) : -1;
    if (index < 0) {
      if (source) zip_source_free(source);
      const std::string why = library_text(zip_strerror(zip));
      zip_discard(zip);
      discard_temporary(tmp);
      throw file_error(path, 0, "cannot add " + quote_input(name) + ": " + why);
    }
    zip_set_file_compression(zip, static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0);  // as np.savez
  }
  if (zip_close(zip) != 0) {
    const std::string why = library_text(zip_strerror(zip));
    zip_discard(zip);
    discard_temporary(tmp);  // and libzip's own "<tmp>.XXXXXX", should it have left one
    throw file_error(path, 0, "cannot write the archive: " + why);
  }
  commit_temporary(tmp, path);
}

}  // namespace flow
