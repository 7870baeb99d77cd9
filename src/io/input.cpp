#include <ntrailer/io/input.hpp>
#include <ntrailer/io/scenario.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace ntrailer {
namespace {

// Paths are quoted longer than values (the tail of a path is often what tells two apart), but
// within the 200 bytes a message quotes of any argument.
constexpr std::size_t kMaxQuotedPathBytes = 200;

// The length of the well-formed UTF-8 sequence starting at text[i] (RFC 3629, Table 3-7 of
// the Unicode standard), or 0 when none starts there.
std::size_t utf8_sequence(std::string_view text, std::size_t i) noexcept {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  // The lead byte fixes the length and the range allowed for the second byte.
  std::size_t length = 0;
  unsigned char lo = 0x80, hi = 0xbf;
  if (c >= 0xc2 && c <= 0xdf) {
    length = 2;
  } else if (c >= 0xe0 && c <= 0xef) {
    length = 3;
    if (c == 0xe0) lo = 0xa0;  // no overlongs below U+0800
    if (c == 0xed) hi = 0x9f;  // no surrogates U+D800..U+DFFF
  } else if (c >= 0xf0 && c <= 0xf4) {
    length = 4;
    if (c == 0xf0) lo = 0x90;  // no overlongs below U+10000
    if (c == 0xf4) hi = 0x8f;  // nothing above U+10FFFF
  } else {
    return 0;  // a continuation byte, an overlong lead (C0, C1) or F5..FF
  }
  if (text.size() - i < length) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < length; ++k)
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
  return length;
}

// The code point of the well-formed sequence of `length` bytes at text[i].
char32_t code_point(std::string_view text, std::size_t i, std::size_t length) noexcept {
  const auto byte = [&](std::size_t k) { return char32_t(static_cast<unsigned char>(text[k])); };
  if (length == 1) return byte(i);
  char32_t cp = byte(i) & (0x7f >> length);
  for (std::size_t k = 1; k < length; ++k) cp = (cp << 6) | (byte(i + k) & 0x3f);
  return cp;
}

// Characters that would break a one-line message or change how the rest of it is shown.
bool unprintable(char32_t cp) noexcept {
  return cp < 0x20 || (cp >= 0x7f && cp <= 0x9f) || cp == 0x2028 || cp == 0x2029 ||
         (cp >= 0x202a && cp <= 0x202e) || (cp >= 0x2066 && cp <= 0x2069);
}

const char* file_kind(mode_t mode) noexcept {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

// Closes the descriptor on every path out of read_bounded_file.
struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::optional<std::size_t> check_utf8(std::string_view text) noexcept {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_sequence(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::nullopt;
}

std::string one_line(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence(s, i);
    if (n == 0) {
      out += '?';
      ++i;
      continue;
    }
    if (unprintable(code_point(s, i, n)))
      out += '?';
    else
      out.append(s, i, n);
    i += n;
  }
  return out;
}

std::string shorten(std::string_view s, std::size_t max_bytes) {
  if (s.size() <= max_bytes) return std::string(s);
  std::size_t end = 0;
  for (std::size_t n; end < max_bytes; end += n) {
    n = utf8_sequence(s, end);
    if (n == 0) n = 1;  // a stray byte: kept as one byte (one_line shows it as '?')
    if (end + n > max_bytes) break;
  }
  return std::string(s.substr(0, end)) + "... (" + std::to_string(s.size()) + " bytes)";
}

std::string error_line(std::string_view message, const std::vector<std::string>& arguments) {
  std::string m(message);
  for (const std::string& a : arguments) {
    if (a.size() <= kMaxQuotedArgumentBytes) continue;
    const std::string short_a = shorten(a, kMaxQuotedArgumentBytes);
    for (std::size_t at = m.find(a); at != std::string::npos; at = m.find(a, at + short_a.size()))
      m.replace(at, a.size(), short_a);
  }
  // A long argument may also be quoted already cut by a layer (a prefix of it): cut what is left
  // of the message as a whole.
  return one_line(shorten(m, kMaxMessageBytes));
}

std::optional<long> checked_periods(double duration, double period, long max) noexcept {
  if (!std::isfinite(duration) || !std::isfinite(period) || !(period > 0)) return std::nullopt;
  const std::optional<long> k = checked_integer<long>(std::round(duration / period));
  if (!k || *k < 1 || *k > max) return std::nullopt;
  return k;
}

namespace {

// Throws the messages of read_bounded_file: "<key>: names <what> (got '<path>')" or
// "<path>: is <what>".
struct FileFailure {
  const std::string& path;
  const std::string& key_path;
  [[noreturn]] void fail(const std::string& names, const std::string& is) const {
    if (key_path.empty()) throw ScenarioError(shorten(path, kMaxQuotedPathBytes) + ": " + is);
    throw ScenarioError(key_path + ": " + names + " (got '" + shorten(path, kMaxQuotedPathBytes) +
                        "')");
  }
  [[noreturn]] void fail_errno(const char* doing, int error) const {
    const std::string reason = std::strerror(error);
    if (error == ENOENT) fail("names a file that does not exist", "does not exist");
    if (error == ELOOP) fail("names a symbolic link loop", "is a symbolic link loop");
    fail(std::string("names a file that cannot be ") + doing + ": " + reason,
         std::string("cannot be ") + doing + ": " + reason);
  }
  [[noreturn]] void fail_kind(mode_t mode) const {
    const std::string kind = file_kind(mode);
    fail("names " + kind + ", not a file", "is " + kind + ", not a file");
  }
  [[noreturn]] void too_large(std::size_t max_bytes) const {
    const std::string t = "larger than " + std::to_string(max_bytes) + " bytes";
    fail("names a file " + t, "is " + t);
  }
};

// Opens a regular file for reading without ever blocking or opening a device: stat first (a
// device is never opened), fstat after the open for the file we got. Fills `st`.
int open_regular_file(const FileFailure& f, struct stat& st) {
  const std::string& path = f.path;
  if (path.empty()) f.fail("is an empty file name", "is an empty file name");
  if (path.find('\0') != std::string::npos)
    f.fail("names a file with a NUL byte in its name", "has a NUL byte in its name");
  if (::stat(path.c_str(), &st) != 0) f.fail_errno("opened", errno);
  if (!S_ISREG(st.st_mode)) f.fail_kind(st.st_mode);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) f.fail_errno("opened", errno);
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    f.fail_errno("read", error);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    f.fail_kind(st.st_mode);
  }
  return fd;
}

thread_local FileReadLog* t_file_log = nullptr;

}  // namespace

std::string read_bounded_file(const std::string& path, std::size_t max_bytes,
                              const std::string& key_path) {
  const FileFailure f{path, key_path};
  struct stat st {};
  FileDescriptor file{open_regular_file(f, st)};
  // A regular file's size is known: a sparse one is refused without reading its zeros.
  if (st.st_size > 0 && std::uintmax_t(st.st_size) > max_bytes) f.too_large(max_bytes);
  std::string text;
  // st_size is a hint only (the file may grow or shrink while it is read).
  if (st.st_size > 0) text.reserve(std::min<std::size_t>(std::size_t(st.st_size), max_bytes) + 1);
  // Reads up to one byte past the cap, which tells "exactly max_bytes" from "larger".
  const std::size_t limit = max_bytes < SIZE_MAX ? max_bytes + 1 : max_bytes;
  char buffer[1 << 16];
  while (text.size() <= max_bytes) {
    const std::size_t want = std::min(sizeof buffer, limit - text.size());
    const ssize_t got = ::read(file.fd, buffer, want);
    if (got < 0) {
      if (errno == EINTR) continue;
      f.fail_errno("read", errno);
    }
    if (got == 0) {
      FileReadLog::note(path, text);
      return text;
    }
    text.append(buffer, std::size_t(got));
  }
  f.too_large(max_bytes);
}

// ---- cells ----------------------------------------------------------------------------------

std::optional<double> parse_number_cell(std::string_view cell) noexcept {
  // The grammar first (from_chars alone would take "inf", "nan" and "1e5garbage"'s prefix).
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < cell.size() && cell[i] >= '0' && cell[i] <= '9') ++i;
    return i > from;
  };
  if (i < cell.size() && cell[i] == '-') ++i;
  if (!digits()) return std::nullopt;
  if (i < cell.size() && cell[i] == '.') {
    ++i;
    if (!digits()) return std::nullopt;
  }
  if (i < cell.size() && (cell[i] == 'e' || cell[i] == 'E')) {
    ++i;
    if (i < cell.size() && (cell[i] == '+' || cell[i] == '-')) ++i;
    if (!digits()) return std::nullopt;
  }
  if (i != cell.size()) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

namespace {

// Digits only, no leading zero but "0" itself.
bool canonical_digits(std::string_view d) noexcept {
  if (d.empty() || d.size() > 20) return false;
  for (char c : d)
    if (c < '0' || c > '9') return false;
  return d.size() == 1 || d[0] != '0';
}

}  // namespace

std::optional<long long> parse_integer_cell(std::string_view cell, long long lo,
                                            long long hi) noexcept {
  const bool negative = !cell.empty() && cell[0] == '-';
  const std::string_view d = negative ? cell.substr(1) : cell;
  if (!canonical_digits(d) || (negative && d == "0")) return std::nullopt;
  long long v = 0;
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (r.ec != std::errc() || r.ptr != cell.data() + cell.size() || v < lo || v > hi)
    return std::nullopt;
  return v;
}

std::optional<std::uint64_t> parse_unsigned_cell(std::string_view cell) noexcept {
  if (!canonical_digits(cell)) return std::nullopt;
  std::uint64_t v = 0;
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (r.ec != std::errc() || r.ptr != cell.data() + cell.size()) return std::nullopt;
  return v;
}

std::optional<bool> parse_flag_cell(std::string_view cell) noexcept {
  if (cell == "0") return false;
  if (cell == "1") return true;
  return std::nullopt;
}

std::string content_hash(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// ---- the log of files read ----------------------------------------------------------------

FileReadLog::FileReadLog() noexcept : previous_(t_file_log) {
  t_file_log = this;
}

FileReadLog::~FileReadLog() {
  t_file_log = previous_;
}

void FileReadLog::note(const std::string& path, std::string_view bytes) {
  FileReadLog* log = t_file_log;
  if (!log) return;
  for (const Entry& e : log->entries_)
    if (e.path == path) return;
  log->entries_.push_back({path, content_hash(bytes)});
}

// ---- line by line ---------------------------------------------------------------------------

BoundedLineReader::BoundedLineReader(const std::string& path, std::size_t max_bytes,
                                     std::size_t max_line_bytes)
    : path_(path), max_bytes_(max_bytes), max_line_bytes_(max_line_bytes) {
  const std::string no_key;
  const FileFailure f{path_, no_key};
  struct stat st {};
  fd_ = open_regular_file(f, st);
  if (st.st_size > 0 && std::uintmax_t(st.st_size) > max_bytes_) {
    ::close(fd_);
    fd_ = -1;
    f.too_large(max_bytes_);
  }
}

BoundedLineReader::~BoundedLineReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool BoundedLineReader::fill() {
  if (eof_) return false;
  char chunk[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd_, chunk, sizeof chunk);
    if (got < 0) {
      if (errno == EINTR) continue;
      const std::string no_key;
      FileFailure{path_, no_key}.fail_errno("read", errno);
    }
    if (got == 0) {
      eof_ = true;
      return false;
    }
    total_ += std::size_t(got);
    if (total_ > max_bytes_) FileFailure{path_, std::string()}.too_large(max_bytes_);
    if (pos_ > 0) {
      buffer_.erase(0, pos_);
      pos_ = 0;
    }
    buffer_.append(chunk, std::size_t(got));
    return true;
  }
}

bool BoundedLineReader::next(std::string& line) {
  for (;;) {
    const std::size_t nl = buffer_.find('\n', pos_);
    if (nl != std::string::npos) {
      if (nl - pos_ > max_line_bytes_) break;
      line.assign(buffer_, pos_, nl - pos_);
      pos_ = nl + 1;
      ++line_;
      return true;
    }
    if (buffer_.size() - pos_ > max_line_bytes_) break;
    if (!fill()) {
      if (pos_ >= buffer_.size()) return false;
      line.assign(buffer_, pos_, std::string::npos);
      pos_ = buffer_.size();
      ++line_;
      return true;
    }
  }
  throw ScenarioError(shorten(path_, kMaxQuotedPathBytes) + ":" + std::to_string(line_ + 1) +
                      ": is a line longer than " + std::to_string(max_line_bytes_) + " bytes");
}

}  // namespace ntrailer
