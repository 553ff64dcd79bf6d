// limbnav: Moon limb-based optical navigation with star-tracker images.
// Usage: limbnav <command> [--flags]; `limbnav help` lists the commands and
// `limbnav <command> --help` shows that command's flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "apps/command.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/staging.h"

namespace limbnav {
namespace {

std::vector<std::string>& MutablePositional() {
  static std::vector<std::string> args;
  return args;
}

// Exit statuses of every command (README "Exit codes").
constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;  // a bug or the system (no memory, disk full)
constexpr int kExitUsage = 2;     // bad flags or bad input, one line names it
// kExitNoEstimate (apps/command.h) = 3: the run finished but its estimate
// is not usable (batch, calibrate, filter, locate).

const char kExitCodeTable[] =
    "Exit status:\n"
    "  0    success\n"
    "  1    internal error (a bug, or the system: out of memory, disk "
    "full); the\n"
    "       message starts with 'internal error'\n"
    "  2    bad command line or bad input: one line names the flag, "
    "file, line or\n"
    "       field; nothing is written\n"
    "  3    the run finished but gave no usable estimate (batch or "
    "calibrate not\n"
    "       converged or singular covariance: no calibration file; filter "
    "diverged;\n"
    "       locate failed); its diagnostic outputs are written\n"
    "  130  interrupted (SIGINT; 143 SIGTERM, 129 SIGHUP): unfinished "
    "outputs\n"
    "       removed, completed ones kept\n";

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "limbnav: Moon limb-based optical navigation with star-tracker "
               "images\n\nUsage: limbnav <command> [--flag=value ...]\n\n"
               "Commands:\n");
  for (const Command& command : Commands()) {
    std::fprintf(out, "  %-12s %s\n", command.name, command.summary);
  }
  std::fprintf(out,
               "\n`limbnav help <command>` (or `limbnav <command> --help`) "
               "shows the flags of one\ncommand; a command refuses every "
               "other flag.\n\n%s\n"
               "Files, formats and conventions: docs/architecture.md and "
               "docs/datasets.md;\nfailure behaviour: docs/reliability.md.\n",
               kExitCodeTable);
}

// The flags `command` accepts: its own (defined in its flags_file), its
// shared_flags and --quiet. Aborts (a programming error) if a shared name
// is not a flag.
std::vector<gflags::CommandLineFlagInfo> AllowedFlags(const Command& command) {
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  const std::string shared =
      std::string(",") + command.shared_flags + ",quiet,";
  std::vector<gflags::CommandLineFlagInfo> allowed;
  for (const auto& flag : flags) {
    const std::string file = flag.filename;
    const std::size_t n = std::strlen(command.flags_file);
    const bool own = file.size() >= n &&
                     file.compare(file.size() - n, n, command.flags_file) == 0;
    const bool listed = shared.find("," + flag.name + ",") != std::string::npos;
    if (own || listed) allowed.push_back(flag);
  }
  std::string rest = command.shared_flags;
  std::size_t begin = 0;
  while (begin < rest.size()) {
    std::size_t end = rest.find(',', begin);
    if (end == std::string::npos) end = rest.size();
    gflags::CommandLineFlagInfo info;
    CHECK(gflags::GetCommandLineFlagInfo(
        rest.substr(begin, end - begin).c_str(), &info))
        << command.name << ": shared flag '" << rest.substr(begin, end - begin)
        << "' is not defined";
    begin = end + 1;
  }
  return allowed;
}

void PrintCommandHelp(const Command& command) {
  std::printf("limbnav %s: %s\n\nFlags:\n", command.name, command.summary);
  for (const auto& flag : AllowedFlags(command)) {
    std::printf("  --%s (%s; default: \"%s\")\n      %s\n",
                flag.name.c_str(),
                flag.type.c_str(),
                flag.default_value.c_str(),
                flag.description.c_str());
  }
  std::printf("\nAny other flag is refused (exit 2).\n\n%s", kExitCodeTable);
}

// Thrown for a command-line error; printed as one line, exit 2.
struct UsageError {
  std::string message;
};

// Parses argv[2..] of `command` into the gflags variables and the
// positional arguments, accepting only the command's flags. Flag names may
// use hyphens for underscores (--exposure-ms). Syntax as gflags':
// --name=value, --name value, -name, --name / --noname for booleans; "--"
// ends the flags.
void ParseCommandFlags(const Command& command, int argc, char** argv) {
  const std::vector<gflags::CommandLineFlagInfo> allowed =
      AllowedFlags(command);
  auto find =
      [&](const std::string& name) -> const gflags::CommandLineFlagInfo* {
    for (const auto& flag : allowed) {
      if (flag.name == name) return &flag;
    }
    return nullptr;
  };
  const std::string see =
      std::string(" (see limbnav help ") + command.name + ")";
  bool flags_done = false;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (flags_done || arg.size() < 2 || arg[0] != '-') {
      MutablePositional().push_back(arg);
      continue;
    }
    if (arg == "--") {
      flags_done = true;
      continue;
    }
    const std::size_t dashes = arg[1] == '-' ? 2 : 1;
    const std::size_t eq = arg.find('=');
    const std::string written = arg.substr(0, std::min(eq, arg.size()));
    std::string name = written.substr(dashes);
    std::replace(name.begin(), name.end(), '-', '_');
    const bool has_value = eq != std::string::npos;
    std::string value = has_value ? arg.substr(eq + 1) : "";
    const gflags::CommandLineFlagInfo* flag = find(name);
    if (flag == nullptr && !has_value && name.rfind("no", 0) == 0) {
      const gflags::CommandLineFlagInfo* negated = find(name.substr(2));
      if (negated != nullptr && negated->type == "bool") {
        flag = negated;
        name = negated->name;
        value = "false";
      }
    } else if (flag != nullptr && flag->type == "bool" && !has_value) {
      value = "true";
    } else if (flag != nullptr && !has_value) {
      if (i + 1 >= argc) {
        throw UsageError{written + ": needs a value (" + flag->type + ")" +
                         see};
      }
      value = argv[++i];
    }
    if (flag == nullptr || name.empty()) {
      throw UsageError{"unknown flag " + written + " for this command" + see};
    }
    if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
      throw UsageError{written + ": '" + value + "' is not a valid " +
                       flag->type + " value" + see};
    }
  }
}

}  // namespace

const std::vector<std::string>& PositionalArgs() { return MutablePositional(); }

}  // namespace limbnav

int main(int argc, char** argv) {
  using limbnav::Command;
  // Stage lines reach a pipe or a log as they are printed.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc < 2) {
    limbnav::PrintUsage(stderr);
    return limbnav::kExitUsage;
  }
  if (std::strcmp(argv[1], "help") == 0 ||
      std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    if (argc >= 3 && std::strcmp(argv[1], "help") == 0) {
      for (const Command& command : limbnav::Commands()) {
        if (argv[2] == std::string(command.name)) {
          limbnav::PrintCommandHelp(command);
          return limbnav::kExitOk;
        }
      }
      std::fprintf(stderr,
                   "limbnav: unknown command '%s' (see limbnav help)\n",
                   argv[2]);
      return limbnav::kExitUsage;
    }
    limbnav::PrintUsage(stdout);
    return limbnav::kExitOk;
  }
  const Command* command = nullptr;
  for (const Command& candidate : limbnav::Commands()) {
    if (argv[1] == std::string(candidate.name)) command = &candidate;
  }
  if (command == nullptr) {
    std::fprintf(
        stderr, "limbnav: unknown command '%s' (see limbnav help)\n", argv[1]);
    return limbnav::kExitUsage;
  }
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--") == 0) break;
    if (std::strcmp(argv[i], "--help") == 0 ||
        std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "-help") == 0) {
      limbnav::PrintCommandHelp(*command);
      return limbnav::kExitOk;
    }
  }
  try {
    limbnav::ParseCommandFlags(*command, argc, argv);
  } catch (const limbnav::UsageError& e) {
    std::fprintf(stderr, "limbnav %s: %s\n", command->name, e.message.c_str());
    return limbnav::kExitUsage;
  }
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  // Ctrl-C or a kill removes this run's unfinished outputs (before any
  // worker thread starts, so that every thread inherits the blocked mask).
  limbnav::InstallInterruptCleanup(std::string("limbnav ") + command->name);
  try {
    return command->main();
  } catch (const limbnav::Error& e) {
    std::fprintf(stderr, "limbnav %s: error: %s\n", command->name, e.what());
    return limbnav::kExitUsage;
  } catch (const std::bad_alloc&) {
    std::fprintf(
        stderr, "limbnav %s: internal error: out of memory\n", command->name);
    return limbnav::kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(
        stderr, "limbnav %s: internal error: %s\n", command->name, e.what());
    return limbnav::kExitInternal;
  }
}
