// STR segments files (str/str_io.h): the text parses or is refused with
// limbnav::Error; what is accepted keeps the header's rules (lengths >= 1,
// readout order, no overlap) and survives FormatSegmentsCsv ->
// ParseSegmentsCsv exactly.
#include "fuzz/fuzz_util.h"
#include "limbnav/str/str_io.h"

namespace {

bool Same(const limbnav::SegmentFrames& a, const limbnav::SegmentFrames& b) {
  if (a.size() != b.size()) return false;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    if (ia->first != ib->first) return false;
    const auto& sa = ia->second.segments;
    const auto& sb = ib->second.segments;
    if (sa.size() != sb.size()) return false;
    for (size_t i = 0; i < sa.size(); ++i) {
      if (sa[i].row != sb[i].row || sa[i].col_start != sb[i].col_start ||
          sa[i].length != sb[i].length || sa[i].sum != sb[i].sum) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  SegmentFrames frames;
  if (!fuzz::Accepts([&] {
        frames = ParseSegmentsCsv(fuzz::AsText(data, size), "segments.csv");
      })) {
    return 0;
  }
  for (const auto& [frame, set] : frames) {
    LIMBNAV_FUZZ_CHECK(frame >= 0);
    for (size_t i = 0; i < set.segments.size(); ++i) {
      const Segment& s = set.segments[i];
      LIMBNAV_FUZZ_CHECK(s.row >= 0 && s.col_start >= 0 && s.length >= 1);
      if (i > 0) {
        const Segment& p = set.segments[i - 1];
        LIMBNAV_FUZZ_CHECK(p.row < s.row ||
                           (p.row == s.row && p.col_end() < s.col_start));
      }
    }
  }
  const SegmentFrames again =
      ParseSegmentsCsv(FormatSegmentsCsv(frames, true), "round-trip.csv");
  LIMBNAV_FUZZ_CHECK(Same(frames, again));
  return 0;
}
