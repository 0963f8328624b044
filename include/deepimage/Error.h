#pragma once
// Errors the user can act on: a bad file, a bad argument, a missing data set.
// The CLI maps them to exit code 2; everything else is a bug.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace deepimage {

namespace detail {

inline std::string escapeUnprintable(std::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const auto b = static_cast<uint8_t>(text[i]);
    if (b >= 0x20 && b < 0x7f) {
      out += char(b);
      ++i;
      continue;
    }
    // A whole, valid UTF-8 sequence of a printable code point stays as it is (non-ASCII names).
    const size_t n = b >= 0xf0 && b < 0xf5 ? 4 : b >= 0xe0 ? 3 : b >= 0xc2 && b < 0xe0 ? 2 : 0;
    bool valid = n > 0 && i + n <= text.size();
    uint32_t cp = n == 4 ? b & 7u : n == 3 ? b & 15u : b & 31u;
    for (size_t k = 1; valid && k < n; ++k) {
      const auto c = static_cast<uint8_t>(text[i + k]);
      valid = (c & 0xc0) == 0x80;
      cp = (cp << 6) | (c & 0x3fu);
    }
    valid = valid && cp >= 0xa0 && !(n == 3 && cp < 0x800) && !(n == 4 && cp < 0x10000) &&
            cp <= 0x10ffff && !(cp >= 0xd800 && cp < 0xe000);
    if (valid) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    static const char kDigits[] = "0123456789abcdef";
    out += "\\x";
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
    ++i;
  }
  return out;
}

}  // namespace detail

// Text that came from a file or an argument, safe to quote in a one-line message: control
// bytes, invalid UTF-8 and C1 controls become \xNN (a file must not drive the terminal), and
// past `limit` bytes the middle is cut to "...", so a 100 KB path stays a short line.
inline std::string printable(std::string_view text, size_t limit = 256) {
  if (text.size() <= limit || limit < 16) return detail::escapeUnprintable(text);
  const auto isContinuation = [&text](size_t at) {
    return at < text.size() && (static_cast<uint8_t>(text[at]) & 0xc0) == 0x80;
  };
  size_t head = limit / 2;
  while (head > 0 && isContinuation(head)) --head;  // cut between characters
  size_t tail = text.size() - (limit - limit / 2 - 3);
  while (tail < text.size() && isContinuation(tail)) ++tail;
  return detail::escapeUnprintable(text.substr(0, head)) + "..." +
         detail::escapeUnprintable(text.substr(tail));
}

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input file that cannot be used; the message always starts with the path (made printable).
class FileError : public Error {
 public:
  FileError(const std::string& path, const std::string& problem)
      : Error(printable(path) + ": " + problem), mPath(path) {}
  const std::string& path() const { return mPath; }

 private:
  std::string mPath;
};

}  // namespace deepimage
