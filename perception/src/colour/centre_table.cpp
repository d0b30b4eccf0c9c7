#include <algorithm>

#include "clustering_kernels.hpp"

namespace easel::perception::detail {

CentreTable::CentreTable(std::span<const ColourVec> centres, int capacity) {
  const int lanes = std::max<int>({8, capacity, static_cast<int>(centres.size())});
  const auto padded = static_cast<std::size_t>((lanes + 7) / 8 * 8);
  c0_.assign(padded, kFarAway);
  c1_.assign(padded, kFarAway);
  c2_.assign(padded, kFarAway);
  for (const ColourVec& c : centres)
    push_back(c);
}

void CentreTable::set(int m, const ColourVec& c) {
  c0_[m] = c[0];
  c1_[m] = c[1];
  c2_[m] = c[2];
}

void CentreTable::push_back(const ColourVec& c) {
  set(size_++, c);
}

std::vector<ColourVec> CentreTable::to_vector() const {
  std::vector<ColourVec> out;
  out.reserve(static_cast<std::size_t>(size_));
  for (int m = 0; m < size_; ++m)
    out.push_back(at(m));
  return out;
}

}  // namespace easel::perception::detail
