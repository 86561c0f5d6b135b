// GoogleTests of the geometry rules of pair mr/dipole's own halo (mr_halo.h): the
// periodic image range, the rule that lists each pair once, the half-skin check and
// the bound on the image count. References by brute force over the shifts.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mr_halo.h"

namespace {

// every shift s that brings some coordinate in [gmin, gmax] into [lo, hi), brute force
int needed_range(double lo, double hi, double gmin, double gmax, double prd)
{
  int need = 0;
  for (int s = -200; s <= 200; ++s) {
    // [gmin + s prd, gmax + s prd] meets [lo, hi)
    if (gmax + s * prd >= lo && gmin + s * prd < hi) need = std::abs(s) > need ? std::abs(s) : need;
  }
  return need;
}

TEST(HaloGeometry, ImageRangeCoversEveryNeededShift)
{
  const double prd = 25e-6;
  for (int k = 0; k < 400; ++k) {
    // region of a subdomain widened by a pad from 0.1 to ~5 periods, atoms in the box
    const double pad = prd * (0.1 + 0.0125 * k);
    const double sub0 = prd * 0.25 * (k % 4), sub1 = sub0 + prd * 0.25;
    const double lo = sub0 - pad, hi = sub1 + pad;
    const double gmin = prd * 0.01 * (k % 7), gmax = prd * (0.99 - 0.01 * (k % 5));
    const int n = MR::image_range(lo, hi, gmin, gmax, prd);
    const int need = needed_range(lo, hi, gmin, gmax, prd);
    EXPECT_GE(n, need) << "k " << k;
    EXPECT_LE(n, need + 1) << "k " << k;  // at most one shift more than needed
  }
  // regions off to one side (owned atoms that left the box): the needed shifts are
  // all negative, or all positive
  for (int k = 0; k < 40; ++k) {
    const double lo = -prd * (3.3 + 0.1 * k), hi = lo + prd * 1.2;
    for (int side = 0; side < 2; ++side) {
      const double a = side ? prd - hi : lo, b = side ? prd - lo : hi;
      const int n = MR::image_range(a, b, 0.1 * prd, 0.9 * prd, prd);
      const int need = needed_range(a, b, 0.1 * prd, 0.9 * prd, prd);
      EXPECT_GE(n, need) << "k " << k << " side " << side;
      EXPECT_LE(n, need + 1) << "k " << k << " side " << side;
    }
  }
}

TEST(HaloGeometry, EachPairListedOnce)
{
  // two atoms owned by this rank: exactly one of the two lists holds the pair, for
  // every image shift; an atom and its own image: exactly one of the codes +-c; the
  // atom itself (code 0) never
  const int base = 7;
  for (int g = 0; g < 4; ++g)
    for (int gi = 0; gi < 4; ++gi)
      for (int sx = -3; sx <= 3; ++sx)
        for (int sy = -3; sy <= 3; ++sy)
          for (int sz = -3; sz <= 3; ++sz) {
            const int c = MR::image_code(sx, sy, sz, base);
            EXPECT_EQ(MR::image_code(-sx, -sy, -sz, base), -c);
            const bool ij = MR::halo_lists_pair(false, g, gi, c);
            const bool ji = MR::halo_lists_pair(false, gi, g, -c);
            if (g == gi && c == 0) {
              EXPECT_FALSE(ij);
            } else {
              EXPECT_NE(ij, ji) << g << " " << gi << " " << c;
            }
            // another rank's atom: always listed here (each rank keeps its own share)
            EXPECT_TRUE(MR::halo_lists_pair(true, g, gi, c));
          }
  // the codes of distinct shifts are distinct
  std::vector<int> seen;
  for (int sx = -3; sx <= 3; ++sx)
    for (int sy = -3; sy <= 3; ++sy)
      for (int sz = -3; sz <= 3; ++sz) seen.push_back(MR::image_code(sx, sy, sz, base));
  for (size_t a = 0; a < seen.size(); ++a)
    for (size_t b = a + 1; b < seen.size(); ++b) EXPECT_NE(seen[a], seen[b]);
}

TEST(HaloGeometry, HalfSkinCheck)
{
  const double skin = 1e-6;
  MR::HaloRecord r = {1e-6, 2e-6, 3e-6, 2e-6, {0, 0, 1e-11}, 7, 1, 1, -1};
  std::vector<MR::HaloRecord> built(3, r), now(3, r);
  built[1].tag = 8, now[1].tag = 8;
  EXPECT_TRUE(MR::within_half_skin(now, built, skin));
  now[2].x += 0.3e-6, now[2].y -= 0.3e-6, now[2].z += 0.2e-6;  // |d| = 0.469 um < 0.5
  EXPECT_TRUE(MR::within_half_skin(now, built, skin));
  now[2].z += 0.1e-6;  // |d| = 0.51 um
  EXPECT_FALSE(MR::within_half_skin(now, built, skin));
  now = built;
  now[1].tag = 9;  // another atom in this place: the list's indices are stale
  EXPECT_FALSE(MR::within_half_skin(now, built, skin));
  now = built;
  now.pop_back();
  EXPECT_FALSE(MR::within_half_skin(now, built, skin));
}

TEST(HaloGeometry, ImageBound)
{
  const double prd[3] = {125e-6, 25e-6, 70e-6};
  const int pxy[3] = {1, 1, 0}, none[3] = {0, 0, 0};
  // 6 R of 2.5 um + 1 um skin: 16 um reaches one period in x and y: 3 x 3
  EXPECT_EQ(MR::image_bound(15e-6, 1e-6, prd, pxy), 9.0);
  EXPECT_EQ(MR::image_bound(15e-6, 1e-6, prd, none), 1.0);
  // cutoff_factor 1e6: 2.5 m over 125 um and 25 um periods
  const double n = MR::image_bound(2.5, 1e-6, prd, pxy);
  EXPECT_EQ(n, (2 * std::ceil((2.5 + 1e-6) / 125e-6) + 1) * (2 * std::ceil((2.5 + 1e-6) / 25e-6) + 1));
  EXPECT_GT(n, MR::HALO_MAX_IMAGES);
}

}  // namespace
