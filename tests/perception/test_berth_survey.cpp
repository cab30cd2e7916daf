// The berth survey (issue #14): every slip in a marina view, its size and its occupancy, from
// the simulator's LiDAR in the `marina` world (config/worlds/marina.yaml).
#include "berth/perception/berth_map.hpp"
#include "berth/perception/berth_survey.hpp"

#include "sim_scan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>
#include <string>

namespace berth::perception {
namespace {

using testing::BerthTruth;
using testing::Scene;

constexpr double kPier = 0.2;  // the marina's finger piers' thickness (marina.yaml)

/// A truth slip's inner faces (left, right, back) in the world frame.
std::array<Segment, 3> innerFaces(const DockSpec& d) {
  const Pose2& p = d.pose;
  const double hw = d.half_width - 0.5 * kPier, back = 0.5 * d.side_length - 0.05, front = -0.5 * d.side_length - 0.05;
  const auto at = [&](double x, double y) { return p.toParent(Vec2(x, y)); };
  return {Segment{at(front, hw), at(back, hw)}, Segment{at(front, -hw), at(back, -hw)},
          Segment{at(back, -hw), at(back, hw)}};
}

/// Returns of a noiseless scan on each inner face (within 2 cm of it, and more than 1 cm inside
/// its ends): which walls the view shows. A pier's tip is not its inner face: before the
/// sixteenth session, returns within 5 cm of a face's end counted, and a tip seen from close by
/// made a wall "in view" from its first 5 cm.
std::array<int, 3> wallReturns(const DockSpec& d, const std::vector<Vec2>& world_points) {
  std::array<int, 3> n{0, 0, 0};
  const auto faces = innerFaces(d);
  for (std::size_t k = 0; k < 3; ++k) {
    const Segment& f = faces[k];
    const Vec2 u = (f.b - f.a) / f.length();
    for (const Vec2& q : world_points) {
      const double t = (q - f.a).dot(u);
      n[k] += t > 0.01 && t < f.length() - 0.01 && f.distanceTo(q) < 0.02;
    }
  }
  return n;
}

struct ViewResult {
  std::vector<SlipObservation> slips;  // world frame
  std::vector<Vec2> exact_points;      // world frame, noiseless
};

ViewResult survey(const Scene& scene, const Pose2& vessel, std::uint64_t seed, const SurveyConfig& cfg = {}) {
  test::SimScan noisy, exact{testing::SceneLidar(0.0), {}};
  Rng rng(seed);
  ViewResult r;
  ScanPoints pts;
  scanToPoints(exact.take(scene, vessel, rng), Pose2{}, 50.0, pts);
  for (const Vec2& p : pts.xy) r.exact_points.push_back(vessel.toParent(p));
  const ScanView view = noisy.take(scene, vessel, rng);
  scanToPoints(view, Pose2{}, 40.0, pts);
  for (const SlipObservation& o : findSlips(extractFaces(pts, Vec2::Zero(), view.angle_increment, cfg), pts, view, Pose2{}, cfg))
    r.slips.push_back(o.transformed(vessel));
  return r;
}

/// The median of `v`, 1e9 for none (so a target on it fails).
double median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

const BerthTruth* matchTruth(const std::vector<BerthTruth>& truth, const SlipObservation& o) {
  for (const BerthTruth& b : truth) {
    if (b.slip && (b.dock.pose.position() - o.pose.position()).norm() < 0.5 &&
        std::abs(wrapAngle(b.dock.pose.psi - o.pose.psi)) < degToRad(10.0))
      return &b;
  }
  return nullptr;
}

/// What the survey finds over a grid of views of the marina's basin (two headings each).
struct GridResult {
  int views = 0, in_view = 0, detected = 0, phantoms = 0, occupancy_right = 0, measured = 0, free_in_view = 0,
      free_detected = 0, two_in_view = 0, two_detected = 0;
  std::vector<double> width_err, length_err, pos_err;
};

struct Grid {
  double x0, x1, dx, y0, y1, dy;
  std::uint64_t seed;
};

/// A view: the vessel's pose and the seed of its scan's noise.
struct View {
  Pose2 pose;
  std::uint64_t seed;
};

/// A grid's views, two headings at each point, seeds counting up from g.seed.
std::vector<View> gridViews(const Grid& g) {
  std::vector<View> views;
  std::uint64_t seed = g.seed;
  for (double x = g.x0; x <= g.x1 + 1e-9; x += g.dx) {
    for (double y = g.y0; y <= g.y1 + 1e-9; y += g.dy) {
      for (double psi : {0.0, 2.0}) views.push_back({{x, y, psi}, seed++});
    }
  }
  return views;
}

/// `n` views from poses drawn uniformly over the basin west of the slips (x 5 to 13.5 m, y -14 to
/// 8 m, any heading), from one seed.
std::vector<View> randomViews(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<View> views;
  for (int i = 0; i < n; ++i) {
    const double x = rng.uniform(5.0, 13.5), y = rng.uniform(-14.0, 8.0), psi = rng.uniform(-std::numbers::pi, std::numbers::pi);
    views.push_back({{x, y, psi}, rng.next()});
  }
  return views;
}

GridResult surveyViews(const std::vector<View>& views) {
  const Scene scene = Scene::preset("marina");
  const std::vector<BerthTruth> truth = scene.berths();
  GridResult r;
  for (const View& view : views) {
    const double x = view.pose.x, y = view.pose.y, psi = view.pose.psi;
    const ViewResult v = survey(scene, view.pose, view.seed);
    ++r.views;
    for (const SlipObservation& o : v.slips) {
      if (matchTruth(truth, o)) continue;
      ++r.phantoms;
      std::printf("phantom from (%.1f, %.1f, %.0f): (%.2f, %.2f, %.0f deg) %.2f x %.2f\n", x, y, radToDeg(psi), o.pose.x, o.pose.y,
                  radToDeg(o.pose.psi), o.length, o.clear_width);
    }
    for (const BerthTruth& b : truth) {
      if (!b.slip) continue;
      const auto n = wallReturns(b.dock, v.exact_points);
      const int walls = (n[0] >= 15) + (n[1] >= 15) + (n[2] >= 15);
      if (walls < 2) continue;
      if (walls == 2) {  // issue #14's target counts these too (expectGrid asserts two_detected)
        ++r.two_in_view;
        bool hit = false;
        for (const SlipObservation& o : v.slips) hit = hit || matchTruth(truth, o) == &b;
        r.two_detected += hit;
        if (!hit && std::getenv("BERTH_SURVEY_VERBOSE"))
          std::printf("missed (2 walls) %s from (%.1f, %.1f, %.0f): walls %d %d %d%s\n", b.id.c_str(), x, y,
                      radToDeg(psi), n[0], n[1], n[2], b.occupied ? " occupied" : "");
        continue;
      }
      ++r.in_view;
      r.free_in_view += !b.occupied;
      const SlipObservation* seen = nullptr;
      for (const SlipObservation& o : v.slips) {
        if (matchTruth(truth, o) == &b) seen = &o;
      }
      if (!seen) {
        std::printf("missed %s from (%.1f, %.1f, %.0f): walls %d %d %d\n", b.id.c_str(), x, y, radToDeg(psi), n[0],
                    n[1], n[2]);
        continue;
      }
      ++r.detected;
      r.free_detected += !b.occupied;
      r.occupancy_right += seen->occupied == b.occupied;
      r.pos_err.push_back((seen->pose.position() - b.dock.pose.position()).norm());
      if (seen->inner_faces) {
        ++r.measured;
        r.width_err.push_back(std::abs(seen->clear_width - (2.0 * b.dock.half_width - kPier)));
        r.length_err.push_back(std::abs(seen->length - b.dock.side_length));
      }
    }
  }
  std::printf("views %d; slips with all three walls in view %d (free %d), detected %d (free %d), measured from inside "
              "%d, occupancy right %d, phantoms %d; median errors: width %.3f, length %.3f, position %.3f m\n",
              r.views, r.in_view, r.free_in_view, r.detected, r.free_detected, r.measured, r.occupancy_right, r.phantoms,
              median(r.width_err), median(r.length_err), median(r.pos_err));
  std::printf("slips with two walls in view %d, detected %d; with two walls or more %d of %d (%.1f %%)\n", r.two_in_view,
              r.two_detected, r.detected + r.two_detected, r.in_view + r.two_in_view,
              100.0 * (r.detected + r.two_detected) / std::max(1, r.in_view + r.two_in_view));
  return r;
}

GridResult surveyGrid(const Grid& g) { return surveyViews(gridViews(g)); }

/// What every grid of views asserts: its size, the floors of slips detected (of those with all
/// three walls in view, and of those with two), every detected slip's occupancy right, no
/// phantom (or max_phantoms), width and length within 5 cm median.
struct GridFloors {
  int views, min_in_view;
  double detected, two_detected;  ///< fractions
  int max_phantoms = 0;
};
void expectGrid(const GridResult& r, const GridFloors& f) {
  EXPECT_EQ(r.views, f.views);
  EXPECT_GE(r.in_view, f.min_in_view);
  EXPECT_GE(r.detected, f.detected * r.in_view);
  EXPECT_GE(r.two_detected, f.two_detected * r.two_in_view);
  EXPECT_EQ(r.occupancy_right, r.detected);
  EXPECT_LE(r.phantoms, f.max_phantoms);
  EXPECT_LE(median(r.width_err), 0.05);
  EXPECT_LE(median(r.length_err), 0.05);
}

// What the survey does today (docs/perception.md, "Every berth in view"); issue #14's targets are
// >= 99 % detected, no phantom and 5 cm in width and length. A wall is in view with 15 returns on
// its inner face (wallReturns; before the sixteenth session a pier's tip seen from close by counted
// as its inner face, and the grids' counts below were larger).
TEST(BerthSurvey, MarinaViewsShowEverySlipInViewWithItsSizeAndOccupancy) {
  const GridResult r = surveyGrid({6.0, 13.0, 3.5, -14.0, 8.0, 2.75, 1});
  // Three-wall slips 30 of 30, two-wall ones 74 of 74 (sixteenth session).
  expectGrid(r, {54, 28, 0.99, 0.99});
  EXPECT_GE(r.free_detected, 0.85 * r.free_in_view);  // the free slips, the ones a vessel docks into
  EXPECT_LE(median(r.pos_err), 0.08);
}

// A second, denser grid of other views and other noise. The thirteenth session's changes were read
// off the first grid only (95 of 112 slips here then, 1 phantom: S6 measured 4.0 m long; the
// twelfth session's code found 83, with 7 phantoms); the fifteenth session read missed views off
// this one too, so the third grid below is the one nothing was tuned on.
TEST(BerthSurvey, MarinaViewsOfAnotherGridToo) {
  // Three-wall slips 96 of 96, two-wall ones 210 of 210 (sixteenth session); 2 fewer with a short
  // back needing 0.3 m (SurveyConfig::min_short_back_cover is 0.2 m: S6's back seen at its corner
  // from pier 4's line). No phantom (1 before the fifteenth session: S6 4.0 m long, its pier 5 face
  // cut short).
  expectGrid(surveyGrid({5.0, 13.0, 1.6, -13.0, 7.0, 1.7, 5001}), {144, 90, 0.99, 0.99});
}

// A third grid, offset from both, with its own noise: only its totals were looked at (after each of
// the fifteenth session's changes), never its views one by one, so it says how the survey does on
// views it was not made for.
TEST(BerthSurvey, MarinaViewsOfAThirdGridNothingWasTunedOn) {
  // Three-wall slips 86 of 86, two-wall ones 208 of 208 (sixteenth session). With walls counted on
  // their inner faces, the fifteenth session's code found 293 of 294 (99.7 %; 297 of 302, 98.3 %,
  // counted as it then was).
  expectGrid(surveyGrid({5.5, 13.5, 2.0, -13.5, 7.5, 1.5, 9001}), {150, 80, 0.99, 0.99});
}

// A fourth grid, offset from the others: the fifteenth session read its missed views (as the first
// two grids') after the third grid's totals, to find what the survey still misses.
TEST(BerthSurvey, MarinaViewsOfAFourthGrid) {
  // Three-wall slips 100 of 100, two-wall ones 192 of 192 (sixteenth session).
  expectGrid(surveyGrid({6.25, 13.25, 1.75, -13.75, 7.25, 1.5, 7001}), {150, 95, 0.99, 0.99});
}

// The grids look from two headings only, and the scan's first and last rays (its seam, astern)
// never point at the slips from them. 3000 views from random places in the basin, at random
// headings: the sixteenth session read this set's phantoms and misses one by one. Before it, 15
// views showed a phantom: a second, shorter observation of a slip in view (10), a moored boat's end
// or its shadow taken for a pier's tip (4), a pier's face fitted with its tip's returns (1, left).
// 6144 of 6169 slips were found.
TEST(BerthSurvey, MarinaViewsFromRandomPlacesAndHeadings) {
  // Three-wall slips 2056 of 2057, two-wall ones 4100 of 4112: 6156 of 6169 (99.8 %). One phantom:
  // S4 2.7 m long, 3 degrees off, from pier 3's line (its face fitted with its tip's returns).
  expectGrid(surveyViews(randomViews(3000, 20001)), {3000, 2000, 0.995, 0.995, 1});
}

// 3000 other random views, from another seed: measured once, after the sixteenth session's last
// change to the survey, and never read view by view. What the survey does on views it was not made
// for: issue #14's >= 99 %.
TEST(BerthSurvey, MarinaViewsFromRandomPlacesNothingWasTunedOn) {
  // Three-wall slips 2021 of 2021, two-wall ones 4161 of 4172: 6182 of 6193 (99.8 %). Occupancy
  // right in all; width / length 1.1 / 3.9 cm median. One phantom, 5.2 m wide, between pier 6 and the
  // boat moored east of the alongside gap.
  expectGrid(surveyViews(randomViews(3000, 40001)), {3000, 1950, 0.995, 0.995, 1});
}

// Seen from a finger pier's line, the pier shows only its tip: the slips either side of it have
// one side wall in view and the back. Each is found from the shadow the tip casts on the back (its
// other side wall a guess wall_thickness / 2 inside the tip's middle), or, where the back's piece
// in view is too short for a face of its own, from the returns across the side walls' far ends.
TEST(BerthSurvey, ASlipWhoseSidePierIsSeenEndOnIsFound) {
  const Scene scene = Scene::preset("marina");
  const std::vector<BerthTruth> truth = scene.berths();
  int views = 0, found = 0, phantoms = 0;
  std::uint64_t seed = 700;
  for (const double pier_y : {4.5, -6.2}) {  // pier1 (S1 | S2) and pier4 (S4 | S5)
    for (const double x : {8.0, 10.0, 12.0}) {
      const ViewResult v = survey(scene, {x, pier_y, 0.0}, seed++);
      ++views;
      for (const SlipObservation& o : v.slips) {
        const BerthTruth* b = matchTruth(truth, o);
        phantoms += b == nullptr;
        // The free slip beside the pier (S1 north of pier1, S5 south of pier4), its width right.
        if (b && b->id == (pier_y > 0 ? "S1" : "S5")) {
          ++found;
          EXPECT_NEAR(o.clear_width, 2.0 * b->dock.half_width - kPier, 0.1) << b->id << " from x = " << x;
          EXPECT_FALSE(o.inner_faces) << "one side wall is a guess";
        }
      }
    }
  }
  std::printf("views along a pier: %d, the free slip beside it found in %d, phantoms %d\n", views, found, phantoms);
  EXPECT_GE(found, 5);
  EXPECT_EQ(phantoms, 0);
}

// From pier 4's line, pier 4 shows only its tip, and pier 5's face and the side of the boat moored
// in S4 made a slip 4 m wide across it (the marina campaign's seed 1032 met it). The tip's shadow
// on the back splits the pair (tipBetween): 1 such phantom in 102 views along the line (4 without).
TEST(BerthSurvey, APierSeenEndOnBetweenTwoFacesSplitsThem) {
  const Scene scene = Scene::preset("marina");
  const std::vector<BerthTruth> truth = scene.berths();
  int views = 0, phantoms = 0, s5 = 0;
  std::uint64_t seed = 900;
  for (double x = 8.0; x <= 12.0 + 1e-9; x += 0.25) {
    for (const double y : {-6.3, -6.2, -6.1}) {
      for (const double psi : {-0.05, 0.0}) {
        const ViewResult v = survey(scene, {x, y, psi}, seed++);
        ++views;
        for (const SlipObservation& o : v.slips) {
          const BerthTruth* b = matchTruth(truth, o);
          phantoms += b == nullptr;
          if (!b)
            std::printf("phantom along pier 4 from (%.2f, %.2f, %.2f): (%.2f, %.2f, %.0f deg) %.2f x %.2f\n", x, y, psi,
                        o.pose.x, o.pose.y, radToDeg(o.pose.psi), o.length, o.clear_width);
          s5 += b && b->id == "S5";
        }
      }
    }
  }
  std::printf("views along pier 4: %d, S5 found in %d, phantoms %d\n", views, s5, phantoms);
  EXPECT_EQ(views, 102);
  EXPECT_GE(s5, 98);  // 102
  EXPECT_EQ(phantoms, 0);  // 1 before the fifteenth session
}

// The marina's alongside berth A1: the 5 m gap between two moored boats along the south quay
// (face y = -20), its centre at x = 12; the vessel berthed 1 m off the face, heading east.
TEST(BerthSurvey, OneReturnThrownOffByNoiseDoesNotSplitAFace) {
  // A wall 1.2 m long, 8 m ahead, across the rays, one return every 2 cm; the 31st 0.35 m off it
  // (3.5 sigma of the range noise). Then the same wall with a corner: 0.6 m more along a second
  // wall at right angles, which must still split off.
  ScanPoints pts;
  for (int i = 0; i < 60; ++i) {
    pts.xy.emplace_back(8.0 + (i == 30 ? 0.35 : 0.0), -0.6 + 0.02 * i);
    pts.ray.push_back(static_cast<std::uint32_t>(i));
  }
  const SurveyConfig cfg;
  auto faces = extractFaces(pts, Vec2::Zero(), 0.0017, cfg);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_NEAR(faces[0].length(), 1.18, 0.03);
  for (int i = 1; i <= 30; ++i) {
    pts.xy.emplace_back(8.0 + 0.02 * i, 0.58);
    pts.ray.push_back(static_cast<std::uint32_t>(59 + i));
  }
  faces = extractFaces(pts, Vec2::Zero(), 0.0017, cfg);
  ASSERT_GE(faces.size(), 1u);
  EXPECT_NEAR(faces[0].line.direction().x(), 0.0, 0.02);  // the first wall alone, not a chord across the corner
  EXPECT_NEAR(faces[0].length(), 1.18, 0.05);
}

TEST(BerthSurvey, MarinaAlongsideGapBetweenTheMooredBoats) {
  const Scene scene = Scene::preset("marina");
  int views = 0, found = 0, phantoms = 0, occupied = 0;
  std::vector<double> along_err, standoff_err, gap_err, heading_err;
  std::uint64_t seed = 100;
  for (double x = 5.0; x <= 13.0; x += 2.0) {
    for (double y = -17.0; y <= -11.0; y += 2.0) {
      ++views;
      test::SimScan noisy;
      Rng rng(seed++);
      ScanPoints pts;
      const Pose2 vessel{x, y, 0.3 * x};
      const ScanView view = noisy.take(scene, vessel, rng);
      scanToPoints(view, Pose2{}, 40.0, pts);
      const SurveyConfig cfg;
      bool seen = false;
      for (const SlipObservation& local : findAlongside(extractFaces(pts, Vec2::Zero(), view.angle_increment, cfg), pts, cfg)) {
        const SlipObservation o = local.transformed(vessel);
        EXPECT_TRUE(o.alongside);
        if (std::abs(o.pose.y + 19.0) > 0.3 || std::abs(o.pose.x - 12.0) > 1.0) {
          ++phantoms;
          std::printf("alongside phantom from (%.1f, %.1f): (%.2f, %.2f) gap %.2f\n", x, y, o.pose.x, o.pose.y, o.length);
          continue;
        }
        seen = true;
        occupied += o.occupied;
        along_err.push_back(std::abs(o.pose.x - 12.0));
        standoff_err.push_back(std::abs(o.pose.y + 19.0));
        gap_err.push_back(std::abs(o.length - 5.0));
        heading_err.push_back(std::abs(radToDeg(wrapAngle(o.pose.psi))));
      }
      found += seen;
    }
  }
  std::printf("alongside: %d of %d views, phantoms %d, occupied %d; median errors: along %.3f, stand-off %.3f m, gap "
              "%.3f m, heading %.2f deg\n",
              found, views, phantoms, occupied, median(along_err), median(standoff_err), median(gap_err),
              median(heading_err));
  EXPECT_GE(found, views - 2);
  EXPECT_EQ(phantoms, 0);
  EXPECT_EQ(occupied, 0);
  EXPECT_LE(median(along_err), 0.10);
  EXPECT_LE(median(standoff_err), 0.05);
  EXPECT_LE(median(gap_err), 0.15);
  EXPECT_LE(median(heading_err), 1.0);
}

// Inside the gap (A1: quay face y = -20, boats' ends at x 9.5 and 14.5, their sides 1.3 m off the
// quay), where findAlongside no longer sees the boats' sides: the quay line and the gap's ends
// from a track that is off by 0.4 m along, 0.15 m out and 2.5 deg (the seed-1005 lean).
TEST(BerthSurvey, QuayLineAndGapEndsFromInsideTheGap) {
  const Scene scene = Scene::preset("marina");
  const SurveyConfig cfg;
  std::vector<double> angle_err, offset_err, mid_err, gap_err;
  int views = 0, quays = 0, ends = 0;
  std::uint64_t seed = 300;
  for (double x = 11.0; x <= 13.0; x += 0.5) {
    for (double dpsi : {-3.0, 0.0, 3.0}) {
      ++views;
      test::SimScan noisy;
      Rng rng(seed++);
      const Pose2 vessel{x, -19.0 + 0.02 * dpsi, degToRad(dpsi)};
      ScanPoints pts;
      scanToPoints(noisy.take(scene, vessel, rng), Pose2{}, 40.0, pts);
      const Pose2 track{12.4, -18.85, degToRad(-90.0 + 2.5)};  // world: the stand-off point, axis to the quay
      const Pose2 local = vessel.inverse().compose(track);
      const Vec2 axis(std::cos(local.psi), std::sin(local.psi));
      const Vec2 quay = local.position() + cfg.alongside_standoff * axis;
      const auto q = findQuay(pts, quay, axis, 2.5, cfg);
      if (!q) continue;
      ++quays;
      const Vec2 c = vessel.toParent(q->centroid);
      const Vec2 n = Pose2{0.0, 0.0, vessel.psi}.toParent(q->toward_water);
      angle_err.push_back(std::abs(radToDeg(std::atan2(-n.x(), n.y()))));  // truth: (0, 1), out of the quay
      offset_err.push_back(std::abs(c.y() + n.x() / n.y() * (c.x() - 12.0) + 20.0));  // the line's y at x = 12
      const Vec2 on_line = quay + q->toward_water.dot(quay - q->centroid) * axis;  // the measured line, across from the track
      const Vec2 measured_axis = -q->toward_water;
      const auto g = findGapEnds(pts, on_line, measured_axis, 0.3, 1.2, 4.5);
      if (!g) continue;
      ++ends;
      const Vec2 along(-measured_axis.y(), measured_axis.x());
      mid_err.push_back(std::abs(vessel.toParent(on_line + 0.5 * (g->lo + g->hi) * along).x() - 12.0));
      gap_err.push_back(std::abs(g->hi - g->lo - 5.0));
    }
  }
  std::printf("inside the gap: quay in %d of %d views (angle %.2f deg, offset %.4f m), ends in %d (middle %.3f m, gap %.3f m)\n",
              quays, views, median(angle_err), median(offset_err), ends, median(mid_err), median(gap_err));
  EXPECT_EQ(quays, views);
  EXPECT_EQ(ends, views);
  EXPECT_LE(median(angle_err), 0.3);
  EXPECT_LE(median(offset_err), 0.01);
  EXPECT_LE(median(mid_err), 0.03);
  EXPECT_LE(median(gap_err), 0.05);
  // A track more than the gates off finds nothing: 10 deg turned, or 0.6 m out (only water there).
  test::SimScan noisy;
  Rng rng(7);
  ScanPoints pts;
  const Pose2 vessel{12.0, -19.0, 0.0};
  scanToPoints(noisy.take(scene, vessel, rng), Pose2{}, 40.0, pts);
  const Vec2 down(0.0, -1.0);
  EXPECT_FALSE(findQuay(pts, {0.0, -1.0}, Vec2(std::sin(degToRad(10.0)), -std::cos(degToRad(10.0))), 2.5, cfg));
  EXPECT_FALSE(findQuay(pts, {0.0, -0.4}, down, 2.5, cfg));
  EXPECT_TRUE(findQuay(pts, {0.0, -1.0}, down, 2.5, cfg));
}

/// Views from (x, y) for x in xs, heading 0: per slip id, how often it was found (its width within
/// 0.1 m, its occupancy right), and the phantoms.
struct EndOnViews {
  std::map<std::string, int> found;
  int views = 0, phantoms = 0;
};
EndOnViews viewsAlong(double y, const std::vector<double>& xs, std::uint64_t seed) {
  const Scene scene = Scene::preset("marina");
  const std::vector<BerthTruth> truth = scene.berths();
  EndOnViews r;
  for (const double x : xs) {
    const ViewResult v = survey(scene, {x, y, 0.0}, seed++);
    ++r.views;
    for (const SlipObservation& o : v.slips) {
      const BerthTruth* b = matchTruth(truth, o);
      if (!b) {
        ++r.phantoms;
        continue;
      }
      const bool width_right = std::abs(o.clear_width - (2.0 * b->dock.half_width - kPier)) < 0.1;
      EXPECT_TRUE(width_right) << b->id << " from (" << x << ", " << y << "): " << o.clear_width;
      EXPECT_EQ(o.occupied, b->occupied) << b->id << " from (" << x << ", " << y << ")";
      r.found[b->id] += width_right && o.occupied == b->occupied;
    }
  }
  return r;
}

// Along pier 3's line, between the occupied S3 and S4, each boat hides most of its slip's back
// from the sensor: the shadow it casts there starts nearer the side wall in view than a slip's
// width, so the pier tip's shadow is looked for past it (the fourteenth session's code found
// neither slip from any of these views).
TEST(BerthSurvey, OccupiedSlipsSeenAlongTheirSharedPiersLineAreFound) {
  EndOnViews r = viewsAlong(-2.8, {6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0}, 1300);
  std::printf("views along pier 3: %d; S3 found in %d, S4 in %d; phantoms %d\n", r.views, r.found["S3"],
              r.found["S4"], r.phantoms);
  EXPECT_GE(r.found["S3"], r.views - 1);
  EXPECT_GE(r.found["S4"], r.views - 1);  // 7 and 7
  EXPECT_EQ(r.phantoms, 0);
}

// 0.4 m either side of pier 5's line, the pier's face on the sensor's side shows at a grazing
// angle, its returns a metre apart near the quay: the slip across the pier is found from its tip
// and that face (its inner face a wall's thickness in from the face seen, where that is the far
// one), and the slip on the sensor's side with the face as its wall.
TEST(BerthSurvey, SlipsEitherSideOfAPierSeenNearlyEndOnAreFound) {
  EndOnViews r = viewsAlong(-9.6, {6.0, 7.5, 9.0, 10.5, 12.0}, 1400);
  EndOnViews n = viewsAlong(-8.8, {6.0, 7.5, 9.0, 10.5, 12.0}, 1500);
  std::printf("views 0.4 m south of pier 5: S5 found in %d, S6 in %d of %d; north: S5 %d, S6 %d of %d; phantoms %d\n",
              r.found["S5"], r.found["S6"], r.views, n.found["S5"], n.found["S6"], n.views, r.phantoms + n.phantoms);
  EXPECT_GE(r.found["S5"] + n.found["S5"], r.views + n.views - 2);
  EXPECT_GE(r.found["S6"] + n.found["S6"], r.views + n.views - 2);
  EXPECT_EQ(r.phantoms + n.phantoms, 0);
}

// One wall is one face: a piece of it that the split put in a run of its own, fitted a few degrees
// off with its range noise, is merged back into it (from (11.4, -2.8) a 2 m piece of pier 2's face
// at 4 degrees made a slip 2.1 m long inside S3). Over the second grid's views, no two faces lie on
// one line over the same stretch.
TEST(BerthSurvey, NoWallIsTwoFacesOverOneStretch) {
  const Scene scene = Scene::preset("marina");
  int views = 0, doubled = 0;
  std::uint64_t seed = 5001;
  for (double x = 5.0; x <= 13.0 + 1e-9; x += 1.6) {
    for (double y = -13.0; y <= 7.0 + 1e-9; y += 1.7) {
      for (double psi : {0.0, 2.0}) {
        test::SimScan noisy;
        Rng rng(seed++);
        ScanPoints pts;
        const ScanView view = noisy.take(scene, {x, y, psi}, rng);
        scanToPoints(view, Pose2{}, 40.0, pts);
        const SurveyConfig cfg;
        const std::vector<Face> faces = extractFaces(pts, Vec2::Zero(), view.angle_increment, cfg);
        ++views;
        for (const Face& f : faces) {
          for (const Face& g : faces) {
            if (&f == &g || g.length() > f.length() || std::abs(f.line.direction().dot(g.line.direction())) < std::cos(0.1))
              continue;
            const Vec2 u = f.line.direction();
            const double lo = std::max(std::min(u.dot(f.a), u.dot(f.b)), std::min(u.dot(g.a), u.dot(g.b)));
            const double hi = std::min(std::max(u.dot(f.a), u.dot(f.b)), std::max(u.dot(g.a), u.dot(g.b)));
            if (hi - lo > 0.3 && std::abs(f.line.signedDistance(g.mid())) < 0.5 * cfg.inlier_threshold) {
              ++doubled;
              std::printf("two faces over one stretch from (%.1f, %.1f, %.0f): %.2f and %.2f m long\n", x, y, radToDeg(psi),
                          f.length(), g.length());
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(views, 144);
  EXPECT_EQ(doubled, 0);
}

// Seen from the slips' side of the basin, a piece of the south quay may split off its face at a
// slant (two faces over one stretch): the gap along both is one berth, reported once (it was
// twice from (11.3, -5.4), and the map then tracked a second alongside berth 0.1 m off the first).
TEST(BerthSurvey, AnAlongsideGapSeenAlongTwoFacesIsReportedOnce) {
  const Scene scene = Scene::preset("marina");
  int views = 0, twice = 0, seen = 0;
  std::uint64_t seed = 900;
  for (double x = 9.0; x <= 13.0 + 1e-9; x += 0.5) {
    for (double y = -7.0; y <= -3.0 + 1e-9; y += 0.5) {
      test::SimScan noisy;
      Rng rng(seed++);
      ScanPoints pts;
      const Pose2 vessel{x, y, 0.13};
      const ScanView view = noisy.take(scene, vessel, rng);
      scanToPoints(view, Pose2{}, 40.0, pts);
      const SurveyConfig cfg;
      int gaps = 0;
      for (const SlipObservation& o : findAlongside(extractFaces(pts, Vec2::Zero(), view.angle_increment, cfg), pts, cfg))
        gaps += (o.transformed(vessel).pose.position() - Vec2(12.0, -19.0)).norm() < 0.5;
      ++views;
      seen += gaps > 0;
      twice += gaps > 1;
    }
  }
  std::printf("alongside gap from the slips' side: seen in %d of %d views, twice in %d\n", seen, views, twice);
  EXPECT_GE(seen, views / 2);
  EXPECT_EQ(twice, 0);
}

}  // namespace
}  // namespace berth::perception

