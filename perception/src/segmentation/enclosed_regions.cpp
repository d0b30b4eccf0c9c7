// Multi-cut: a leftover unknown region that one class surrounds and that the growth could not enter
// because edges fence it is judged as a whole. A hole between arms or a second object then becomes
// its own cut, without extra marks, where a pixel-by-pixel flood would fill it from its
// surroundings.

#include "easel/perception/segmentation.hpp"
#include "segmentation/workspace.hpp"

namespace easel::perception::cifs {

int cut_enclosed_regions(Workspace& ws, float edge_gate, float border_fraction,
                         float llr_threshold) {
  constexpr int kMinRegion = 16;  // smaller leftovers are noise, not parts
  std::vector<int> region(static_cast<std::size_t>(ws.size()), -1);
  std::vector<int> members;
  std::vector<int> stack;
  int cuts = 0;
  int next_id = 0;
  for (const int seed : ws.unknown_pixels) {
    if (ws.label[static_cast<std::size_t>(seed)] != kUnknown ||
        region[static_cast<std::size_t>(seed)] >= 0) {
      continue;
    }
    const int id = next_id++;
    members.clear();
    stack.assign(1, seed);
    region[static_cast<std::size_t>(seed)] = id;
    int border_pairs[3] = {0, 0, 0};
    int edge_pairs = 0;
    double llr_sum = 0;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      members.push_back(p);
      llr_sum += ws.llr.empty() ? 0.0 : ws.llr[static_cast<std::size_t>(p)];
      ws.for_each_neighbour4(p, [&](int q) {
        const auto l = ws.label[static_cast<std::size_t>(q)];
        if (l == kUnknown) {
          if (region[static_cast<std::size_t>(q)] < 0) {
            region[static_cast<std::size_t>(q)] = id;
            stack.push_back(q);
          }
          return;
        }
        ++border_pairs[l];
        if (ws.pair_edge(p, q) >= edge_gate) ++edge_pairs;
      });
    }
    const int total = border_pairs[kForeground] + border_pairs[kBackground];
    if (static_cast<int>(members.size()) < kMinRegion || total == 0) continue;
    if (border_pairs[kForeground] > 0 && border_pairs[kBackground] > 0) continue;
    if (static_cast<float>(edge_pairs) < border_fraction * static_cast<float>(total)) continue;
    const std::uint8_t surround = border_pairs[kForeground] > 0 ? kForeground : kBackground;
    const double mean_llr = llr_sum / static_cast<double>(members.size());
    const bool favours_other =
        surround == kForeground ? mean_llr < -llr_threshold : mean_llr > llr_threshold;
    if (!favours_other) continue;
    for (const int p : members) {
      ws.label[static_cast<std::size_t>(p)] = other(surround);
      ws.state[static_cast<std::size_t>(p)] = static_cast<std::uint8_t>(PixelState::cut);
    }
    ++cuts;
  }
  return cuts;
}

}  // namespace easel::perception::cifs
