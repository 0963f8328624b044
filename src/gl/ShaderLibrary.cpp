#include "gl/ShaderLibrary.h"

#include <algorithm>
#include <regex>
#include <sstream>

#include "deepimage/Error.h"

namespace deepimage::gl {
namespace {

// Mesa (22.x) parses a #line's source-string number but reports every message as source 0, so
// each file's lines are also numbered from number * kLineStride: the log maps back either way.
constexpr long kLineStride = 100000;

std::string lineDirective(int line, int source) {
  return "#line " + std::to_string(long(source) * kLineStride + line) + " " +
         std::to_string(source) + "\n";
}

// Headers shared with C++ (GlShared.h) hold their C++ side in `#ifdef __cplusplus` ... `#else`
// or `#endif`: those lines never reach GLSL, nor do their #includes. Not nested in itself.
class CppSection {
 public:
  // Whether the line (without leading blanks) goes to GLSL.
  bool keep(const std::string& line) {
    const bool directive = !line.empty() && line[0] == '#';
    if (mDepth < 0) {
      if (directive && line.rfind("#ifdef __cplusplus", 0) == 0) {
        mDepth = 0;
        mElse = false;
        return false;
      }
      return true;
    }
    if (directive && line.rfind("#if", 0) == 0) {
      ++mDepth;
    } else if (directive && line.rfind("#endif", 0) == 0) {
      if (mDepth-- == 0) return false;
    } else if (directive && line.rfind("#else", 0) == 0 && mDepth == 0) {
      mElse = true;
      return false;
    }
    return mElse;
  }

 private:
  int mDepth = -1;  // #if nesting inside the section; -1 outside one
  bool mElse = false;
};

}  // namespace

ShaderLibrary::ShaderLibrary() : ShaderLibrary(embeddedShaderFiles()) {}

ShaderLibrary::ShaderLibrary(const std::vector<ShaderFile>& files) {
  for (const ShaderFile& f : files) mFiles[f.name] = f.text;
}

void ShaderLibrary::set(const std::string& name, std::string text) {
  mFiles[name] = std::move(text);
}

AssembledShader ShaderLibrary::assemble(const std::string& name,
                                        const ShaderDefines& defines) const {
  AssembledShader out;
  out.text = "#version 450 core\n";
  out.files.push_back("<defines>");
  out.text += lineDirective(1, 0);
  for (const auto& [key, value] : defines) out.text += "#define " + key + " " + value + "\n";
  std::vector<std::string> stack, included;
  append(name, out, stack, included);
  return out;
}

void ShaderLibrary::append(const std::string& name, AssembledShader& out,
                           std::vector<std::string>& stack,
                           std::vector<std::string>& included) const {
  const auto it = mFiles.find(name);
  if (it == mFiles.end())
    throw Error("shader file '" + name + "' not found" +
                (stack.empty() ? std::string() : " (included from " + stack.back() + ")"));
  if (std::find(stack.begin(), stack.end(), name) != stack.end())
    throw Error("shader include cycle through " + name);
  if (std::find(included.begin(), included.end(), name) != included.end()) return;
  included.push_back(name);
  stack.push_back(name);
  const int number = int(out.files.size());
  out.files.push_back(name);
  out.text += lineDirective(1, number);
  std::istringstream in(it->second);
  std::string line;
  int lineNo = 0;
  CppSection cpp;
  while (std::getline(in, line)) {
    ++lineNo;
    const size_t first = line.find_first_not_of(" \t");
    if (!cpp.keep(first == std::string::npos ? std::string() : line.substr(first))) {
      out.text += '\n';  // a blank line keeps the file's line numbers
      continue;
    }
    if (first != std::string::npos && line.compare(first, 8, "#include") == 0) {
      const size_t open = line.find('"', first + 8);
      const size_t close = open == std::string::npos ? open : line.find('"', open + 1);
      if (close == std::string::npos)
        throw Error(name + ":" + std::to_string(lineNo) + ": malformed #include");
      append(line.substr(open + 1, close - open - 1), out, stack, included);
      // Back in this file: the next line is lineNo + 1.
      out.text += lineDirective(lineNo + 1, number);
      continue;
    }
    out.text += line;
    out.text += '\n';
  }
  stack.pop_back();
}

std::string mapShaderLog(const std::string& log, const std::vector<std::string>& files) {
  // Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error C1008: ...".
  static const std::regex kMesa(R"(^(\d+):(\d+)\((\d+)\):)");
  static const std::regex kNvidia(R"(^(\d+)\((\d+)\) :)");
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    std::smatch m;
    // The file is the source-string number where the driver reports it, else the line's
    // high digits.
    auto where = [&files](const std::string& source, const std::string& lineText) {
      const long n = std::stol(source), l = std::stol(lineText);
      const long file = n ? n : l / kLineStride;
      const std::string name = size_t(file) < files.size()
                                   ? files[size_t(file)]
                                   : "<source " + std::to_string(file) + ">";
      return name + ":" + std::to_string(l % kLineStride);
    };
    if (std::regex_search(line, m, kMesa))
      line = where(m[1], m[2]) + ":" + m[3].str() + ":" + m.suffix().str();
    else if (std::regex_search(line, m, kNvidia))
      line = where(m[1], m[2]) + ":" + m.suffix().str();
    out += line + "\n";
  }
  return out;
}

}  // namespace deepimage::gl
