// The main of a fuzz target in the normal build (without libFuzzer):
// replays every file of the given directories through the target's
// LLVMFuzzerTestOneInput, so that CTest checks the seed corpus and the
// inputs of past crashes (tests/fuzz_regressions/<target>/) with the same
// entry point the fuzzer ran. A crash fails the test; the input being run is
// printed first.
//   fuzz_x_replay DIR [DIR_IF_PRESENT...]   (DIR must exist and hold files;
//   later directories are skipped when absent)
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>
#include <algorithm>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR [MORE_DIRS...]\n", argv[0]);
    return 2;
  }
  int replayed = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path dir = argv[i];
    if (!std::filesystem::is_directory(dir)) {
      if (i == 1) {
        std::fprintf(stderr, "replay: corpus directory %s is missing\n",
                     dir.c_str());
        return 2;
      }
      continue;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.is_regular_file() && entry.path().filename() != "README.md") {
        files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      std::ifstream in(file, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
      std::fprintf(stderr, "replay: %s (%zu bytes)\n", file.c_str(),
                   bytes.size());
      LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()),
                             bytes.size());
      ++replayed;
    }
  }
  if (replayed == 0) {
    std::fprintf(stderr, "replay: no input files in %s\n", argv[1]);
    return 2;
  }
  std::printf("replay: %d inputs ran without a crash\n", replayed);
  return 0;
}
