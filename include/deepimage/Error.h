#pragma once
// Errors the user can act on: a bad file, a bad argument, a missing data set.
// The CLI maps them to exit code 2; everything else is a bug.
#include <stdexcept>
#include <string>

namespace deepimage {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input file that cannot be used; the message always starts with the path.
class FileError : public Error {
 public:
  FileError(const std::string& path, const std::string& problem)
      : Error(path + ": " + problem), mPath(path) {}
  const std::string& path() const { return mPath; }

 private:
  std::string mPath;
};

}  // namespace deepimage
