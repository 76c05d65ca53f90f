// Georeferencing speed (a benchmark, not a timed test): a 3 x 3 km site at 2 m with rolling
// terrain (1501 x 1501 cells, heights 345-455 m), 300 push-broom lines of 384 rays (+-20 deg)
// from 1800 m, 6 m apart. `site_georef_bench write PACK` writes the pack; `site_georef_bench
// plain|shared PACK [CACHE_TILES]` times every line (plain: intersect per ray; shared: the
// line's RayOrigin computed once) and prints the mean, p50 and p99 per line and the tile reads.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include "lut/site/georef.h"
#include "lut/site/site_pack.h"
#include "tests/site/site_test_util.h"
using namespace brdf::site;
int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: site_georef_bench write|plain|shared PACK [CACHE_TILES]\n");
    return 2;
  }
  const std::string path = argv[2];
  if (std::string(argv[1]) == "write") {
    SiteGrid g;
    g.lat0_deg = 47.3;
    g.lon0_deg = 8.52;
    g.cell_m = 2;
    g.nx = 1501;
    g.ny = 1501;
    g.x0_m = -1500;
    g.y0_m = -1500;
    auto c = test::analytic_site(g, [](double x, double y) {
      return 400 + 40 * std::sin(x / 170.0) * std::cos(y / 230.0) + 15 * std::sin((x + y) / 61.0);
    });
    site_file_writer(c).write(path);
    return 0;
  }
  const bool shared = argc > 1 && std::string(argv[1]) == "shared";
  const std::size_t cache = argc > 3 ? std::stoul(argv[3]) : 16;
  auto site = SiteReader::open(path, cache);
  const int lines = 300, px = 384;
  std::vector<double> ms;
  double sum_range = 0;
  int hits = 0;
  for (int l = 0; l < lines; ++l) {
    const double y = -1000 + 6.0 * l;
    auto t0 = std::chrono::steady_clock::now();
    const Ray r0 = ray_from_enu(*site, {0.0, y, 1800.0}, {0.0, 0.0, -1.0});
    const RayOrigin origin = ray_origin(*site, r0.origin_ecef_m);
    for (int p = 0; p < px; ++p) {
      const double a = (-20.0 + 40.0 * p / (px - 1)) * M_PI / 180;
      const Ray r = ray_from_enu(*site, {0.0, y, 1800.0}, {std::sin(a), 0.0, -std::cos(a)});
      const GroundHit h = shared ? intersect(*site, r, origin) : intersect(*site, r);
      if (h.status == HitStatus::kHit) {
        ++hits;
        sum_range += h.range_m;
      }
    }
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  double tot = 0;
  for (double v : ms) tot += v;
  std::printf("mean %.3f ms/line, p50 %.3f, p99 %.3f, hits %d, mean range %.3f, reads %llu\n",
              tot / lines, ms[lines / 2], ms[lines * 99 / 100], hits, sum_range / hits,
              static_cast<unsigned long long>(site->tile_reads()));
}
