#pragma once
// The commands, one registry line each. A command is a file that defines
// `CommandRun addNameCommand(CLI::App& app)`: it registers its options on a subcommand and
// returns what to run once parsed. A new command is that file and one line in this table
// (in `deepimage --help` order); main.cpp adds them all.
#include <CLI/CLI.hpp>
#include <functional>

// X(Name) for each command: addNameCommand in NameCommand.cpp.
#define DEEPIMAGE_CLI_COMMANDS(X) \
  X(Render)                       \
  X(Scenes)                       \
  X(Stats)                        \
  X(Bench)                        \
  X(Info)                         \
  X(Flatten)                      \
  X(Merge)                        \
  X(Compare)                      \
  X(Cache)                        \
  X(Reproject)                    \
  X(Dof)                          \
  X(Mipmap)                       \
  X(View)

namespace deepimage::cli {

using CommandRun = std::function<int()>;
using AddCommand = CommandRun (*)(CLI::App& app);

#define DEEPIMAGE_CLI_DECLARE_COMMAND(Name) CommandRun add##Name##Command(CLI::App& app);
DEEPIMAGE_CLI_COMMANDS(DEEPIMAGE_CLI_DECLARE_COMMAND)
#undef DEEPIMAGE_CLI_DECLARE_COMMAND

// Every command's adder, in the table's order.
#define DEEPIMAGE_CLI_COMMAND_ADDER(Name) add##Name##Command,
inline constexpr AddCommand kCommands[] = {DEEPIMAGE_CLI_COMMANDS(DEEPIMAGE_CLI_COMMAND_ADDER)};
#undef DEEPIMAGE_CLI_COMMAND_ADDER

}  // namespace deepimage::cli
