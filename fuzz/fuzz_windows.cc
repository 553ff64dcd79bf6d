// STR windows files (str/str_io.h): the text parses or is refused with
// limbnav::Error; what is accepted has size*size pixels per window and
// survives FormatWindowsCsv -> ParseWindowsCsv exactly.
#include "fuzz/fuzz_util.h"
#include "limbnav/str/str_io.h"

namespace {

bool Same(const limbnav::WindowFrames& a, const limbnav::WindowFrames& b) {
  if (a.size() != b.size()) return false;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    if (ia->first != ib->first || ia->second.size() != ib->second.size()) {
      return false;
    }
    for (size_t i = 0; i < ia->second.size(); ++i) {
      const limbnav::Window& wa = ia->second[i];
      const limbnav::Window& wb = ib->second[i];
      if (wa.row0 != wb.row0 || wa.col0 != wb.col0 || wa.size != wb.size ||
          wa.pixels != wb.pixels) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  WindowFrames frames;
  if (!fuzz::Accepts([&] {
        frames = ParseWindowsCsv(fuzz::AsText(data, size), "windows.csv");
      })) {
    return 0;
  }
  for (const auto& [frame, windows] : frames) {
    for (const Window& w : windows) {
      LIMBNAV_FUZZ_CHECK(w.size >= 1);
      LIMBNAV_FUZZ_CHECK(w.pixels.size() ==
                         static_cast<size_t>(w.size) * w.size);
    }
  }
  const WindowFrames again =
      ParseWindowsCsv(FormatWindowsCsv(frames), "round-trip.csv");
  LIMBNAV_FUZZ_CHECK(Same(frames, again));
  return 0;
}
