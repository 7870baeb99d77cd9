#include <ntrailer/io/input.hpp>
#include <ntrailer/io/scenario.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace ntrailer {
namespace {

// Paths are quoted longer than values: the tail of a path is often what tells two apart.
constexpr std::size_t kMaxQuotedPathBytes = 240;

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

std::optional<long> checked_periods(double duration, double period, long max) noexcept {
  if (!std::isfinite(duration) || !std::isfinite(period) || !(period > 0)) return std::nullopt;
  const std::optional<long> k = checked_integer<long>(std::round(duration / period));
  if (!k || *k < 1 || *k > max) return std::nullopt;
  return k;
}

std::string read_bounded_file(const std::string& path, std::size_t max_bytes,
                              const std::string& key_path) {
  const std::string quoted = "'" + shorten(path, kMaxQuotedPathBytes) + "'";
  // "<key>: names <what> (got '<path>')" or "<path>: is <what>".
  const auto fail = [&](const std::string& names, const std::string& is) {
    if (key_path.empty()) throw ScenarioError(shorten(path, kMaxQuotedPathBytes) + ": " + is);
    throw ScenarioError(key_path + ": " + names + " (got " + quoted + ")");
  };
  const auto fail_errno = [&](const char* doing, int error) {
    const std::string reason = std::strerror(error);
    if (error == ENOENT) fail("names a file that does not exist", "does not exist");
    if (error == ELOOP) fail("names a symbolic link loop", "is a symbolic link loop");
    fail(std::string("names a file that cannot be ") + doing + ": " + reason,
         std::string("cannot be ") + doing + ": " + reason);
  };
  const auto fail_kind = [&](mode_t mode) {
    const std::string kind = file_kind(mode);
    fail("names " + kind + ", not a file", "is " + kind + ", not a file");
  };
  if (path.empty()) fail("is an empty file name", "is an empty file name");
  if (path.find('\0') != std::string::npos)
    fail("names a file with a NUL byte in its name", "has a NUL byte in its name");

  // stat first, so that a device is never opened; fstat after the open for the file we got.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail_errno("opened", errno);
  if (!S_ISREG(st.st_mode)) fail_kind(st.st_mode);
  FileDescriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)};
  if (file.fd < 0) fail_errno("opened", errno);
  if (::fstat(file.fd, &st) != 0) fail_errno("read", errno);
  if (!S_ISREG(st.st_mode)) fail_kind(st.st_mode);

  const std::string too_large = "larger than " + std::to_string(max_bytes) + " bytes";
  // A regular file's size is known: a sparse one is refused without reading its zeros.
  if (st.st_size > 0 && std::uintmax_t(st.st_size) > max_bytes)
    fail("names a file " + too_large, "is " + too_large);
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
      fail_errno("read", errno);
    }
    if (got == 0) return text;
    text.append(buffer, std::size_t(got));
  }
  fail("names a file " + too_large, "is " + too_large);
  return text;  // not reached: fail throws
}

}  // namespace ntrailer
