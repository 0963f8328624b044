#pragma once
// Outputs: one policy for every file deepimage writes, and write-then-rename, so a failed or
// interrupted write never leaves a half-written file.
#include <filesystem>
#include <functional>
#include <string>

namespace deepimage::io {

// The output-path policy (docs/CLI.md, "Outputs"). Throws FileError naming the path unless:
// - nothing exists at the path yet, or a regular file does (it is replaced, atomically), and
//   the folder exists; or
// - the path is a pass-through stream, /dev/stdout or /dev/stderr (or /dev/fd/1, /dev/fd/2),
//   which is written directly.
// Anything else is refused: a directory, a device node (/dev/null), a FIFO, a socket, and a
// symbolic link (renaming over it would replace the link, writing through it would let a planted
// link aim an output anywhere: give the target's path instead). `extension` (".json"), when
// given, is the one the file must have.
void checkOutputPath(const std::filesystem::path& path, const std::string& extension = "");

// True for /dev/stdout, /dev/stderr, /dev/fd/1 and /dev/fd/2.
bool isPassThroughOutput(const std::filesystem::path& path);

// Checks the path (checkOutputPath), calls write(tempPath), then renames tempPath to path. The
// temporary file is ".NAME.tmpPID" in the same folder; stale ones of the same output left by a
// process that no longer runs are removed first. On any exception the temporary file is removed
// and the exception propagates; the target is untouched. A pass-through path is written
// directly. Write errors name `path` and give the system's reason.
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write);

// Installs SIGINT, SIGTERM and SIGHUP handlers that remove the temporary files of the writes in
// flight, then end the process by the same signal. For programs (the CLI); a signal the process
// inherited as ignored stays ignored.
void removeTempFilesOnSignal();

// The system's reason for the last failed call (errno), or `fallback` when errno is 0.
std::string systemReason(const std::string& fallback);

}  // namespace deepimage::io
