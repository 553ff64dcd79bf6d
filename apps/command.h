// The `limbnav` executable's subcommands. Each subcommand lives in its own
// file (apps/<name>.cc) with its gflags at the top; its Main turns the flags
// into an Options struct, validates them and calls the testable library
// Run function. Errors (limbnav::Error) are printed by limbnav.cc as one
// line and give exit status 2; the exit statuses are listed there and in
// the README.
#ifndef LIMBNAV_APPS_COMMAND_H_
#define LIMBNAV_APPS_COMMAND_H_

#include <string>
#include <vector>

namespace limbnav {

struct Command {
  const char* name;
  const char* summary;
  // The file that defines the command's flags (for `limbnav <cmd> --help`).
  const char* flags_file;
  int (*main)();  // called after flags are parsed; returns the exit status
  // Flags defined in another file that this command uses too
  // (comma-separated names). The command accepts exactly its own flags
  // (those of flags_file), these, and --quiet; any other flag is refused.
  const char* shared_flags = "";
};

const std::vector<Command>& Commands();

// The exit status of a run that finished without a usable estimate (batch
// or calibrate not converged, filter diverged, locate failed); the others
// are set in limbnav.cc (0 ok, 1 internal error, 2 bad input).
constexpr int kExitNoEstimate = 3;

// Positional arguments left after flag parsing (argv[2..] minus flags).
const std::vector<std::string>& PositionalArgs();

}  // namespace limbnav

#endif  // LIMBNAV_APPS_COMMAND_H_
