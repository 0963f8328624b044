#pragma once
// Write-then-rename, so a failed or interrupted write never leaves a half-written file.
#include <filesystem>
#include <functional>

namespace deepimage::io {

// Calls write(tempPath), then renames tempPath to path. On any exception the temporary file is
// removed and the exception propagates; the target is untouched.
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write);

}  // namespace deepimage::io
