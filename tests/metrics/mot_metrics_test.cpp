// SPDX-License-Identifier: MIT
/// @file CLEAR-MOT, Identity and HOTA on TUD-Campus and TUD-Stadtmitte against the py-motmetrics /
/// TrackEval expected values, plus small hand-checked cases.
#include "geotrack/metrics/mot.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
metrics::MotEvaluation eval_seq(const char* seq) {
  const auto dir = test::data_path("tud-motmetrics") / seq;
  return metrics::evaluate_mot(io::read_mot(dir / "gt.txt"), io::read_mot(dir / "test.txt"));
}
void check6(double got, double want) { CHECK(std::abs(got - want) < 1e-6); }
struct Expected {
  double idf1, idp, idr, recall, precision;
  int mt, pt, ml, fp, fn, idsw, frag;
  double mota, motp, hota, deta, assa, loca;
};
void check_all(const metrics::MotEvaluation& e, const Expected& x) {
  MESSAGE("IDF1 " << e.identity.idf1 << " MOTA " << e.clear.mota << " MOTP " << e.clear.motp << " HOTA " << e.hota.hota
                  << " DetA " << e.hota.det_a << " AssA " << e.hota.ass_a_mean << " LocA " << e.hota.loc_a_mean);
  check6(e.identity.idf1, x.idf1);
  check6(e.identity.idp, x.idp);
  check6(e.identity.idr, x.idr);
  check6(e.clear.recall, x.recall);
  check6(e.clear.precision, x.precision);
  CHECK(e.clear.mostly_tracked == x.mt);
  CHECK(e.clear.partially_tracked == x.pt);
  CHECK(e.clear.mostly_lost == x.ml);
  CHECK(e.clear.false_positives == x.fp);
  CHECK(e.clear.misses == x.fn);
  CHECK(e.clear.id_switches == x.idsw);
  CHECK(e.clear.fragmentations == x.frag);
  check6(e.clear.mota, x.mota);
  check6(e.clear.motp, x.motp);
  check6(e.hota.hota, x.hota);
  check6(e.hota.det_a, x.deta);
  check6(e.hota.ass_a_mean, x.assa);
  check6(e.hota.loc_a_mean, x.loca);
}
}  // namespace

TEST_CASE("mot metrics: TUD-Campus equals the expected values") {
  GEOTRACK_REQUIRE_DATA("tud-motmetrics/TUD-Campus/gt.txt");
  check_all(eval_seq("TUD-Campus"), {0.557659, 0.729730, 0.451253, 0.582173, 0.941441, 1, 6, 1, 13, 150, 7, 7, 0.526462,
                                     0.277201, 0.391397, 0.418047, 0.369121, 0.770052});
}

TEST_CASE("mot metrics: TUD-Stadtmitte equals the expected values") {
  GEOTRACK_REQUIRE_DATA("tud-motmetrics/TUD-Stadtmitte/gt.txt");
  check_all(eval_seq("TUD-Stadtmitte"), {0.644619, 0.819760, 0.531142, 0.608997, 0.939920, 5, 4, 1, 45, 452, 7, 6,
                                         0.564014, 0.345904, 0.397849, 0.392268, 0.408841, 0.737521});
}

TEST_CASE("mot metrics: both sequences combined") {
  GEOTRACK_REQUIRE_DATA("tud-motmetrics/TUD-Campus/gt.txt");
  const std::vector<metrics::MotEvaluation> parts = {eval_seq("TUD-Campus"), eval_seq("TUD-Stadtmitte")};
  const auto all = metrics::combine(parts);
  MESSAGE("overall HOTA " << all.hota.hota << " MOTA " << all.clear.mota << " IDF1 " << all.identity.idf1);
  check6(all.hota.hota, 0.399957);
  check6(all.clear.mota, 0.555116);
  check6(all.identity.idf1, 0.624296);
  check6(all.identity.idp, 0.799176);
  check6(all.clear.motp, 0.330177);
  CHECK(all.clear.false_positives == 58);
  CHECK(all.clear.id_switches == 14);
}

TEST_CASE("mot metrics: perfect tracking and an ID switch") {
  io::MotTable gt, trk;
  for (FrameIndex k = 0; k < 10; ++k) {
    gt.push_back(k, 1, {10.0 * k, 0, 10, 10}, 1, 0);
    gt.push_back(k, 2, {10.0 * k, 50, 10, 10}, 1, 0);
    trk.push_back(k, 7, {10.0 * k, 0, 10, 10}, 1, 0);
    trk.push_back(k, k < 5 ? 8 : 9, {10.0 * k, 50, 10, 10}, 1, 0);
  }
  const auto e = metrics::evaluate_mot(gt, gt);
  CHECK(e.clear.mota == 1.0);
  CHECK(e.identity.idf1 == 1.0);
  CHECK(e.hota.hota == doctest::Approx(1.0));
  const auto s = metrics::evaluate_mot(gt, trk);
  CHECK(s.clear.id_switches == 1);
  CHECK(s.clear.mota == doctest::Approx(1.0 - 1.0 / 20));
  CHECK(s.identity.idtp == doctest::Approx(15));
  CHECK(s.hota.det_a == doctest::Approx(1.0));
  CHECK(s.hota.ass_a_mean < 1.0);
  io::MotTable dup = gt;
  dup.push_back(0, 1, {0, 0, 1, 1}, 1, 0);
  CHECK_THROWS_AS((void)metrics::evaluate_mot(dup, trk), Error);
}
