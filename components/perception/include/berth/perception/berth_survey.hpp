// The berth survey (issue #14): every slip in one scan, not one template.
//
//   scan points (vessel frame, ray order)
//   -> runs of neighbouring returns -> split-and-merge into straight pieces -> each piece a line
//      fitted to its points (total least squares, refitted on its inliers), collinear pieces
//      merged: the wall faces in view (extractFaces)
//   -> slips (findSlips): two parallel faces, the side walls, whose clear width lies within the
//      size bounds, overlapping along their length, with no third parallel face between them
//      that would make a slip with either; and a face across their far ends, the back wall.
//      Each face is the one the sensor sees: where it is a wall's outer face (the sensor
//      outside the slip), berths.wall_thickness is added to reach the inner face (a guess:
//      inner_faces says whether it was needed). The slip's clear width is the distance between
//      the inner faces, its length from the back wall's inner face to the nearer open end of the
//      side walls (as far as both reach), its pose on the mid-line at the template's distance
//      from the back (as DockTemplate: back face at length/2 - thickness/2 ahead of the centre).
//      Occupied: >= occupied_min_points returns inside it (a moored boat) or in its way in,
//      entrance_length in front of its open face between its walls' lines (a boat across it; a
//      pier seen end-on, where two boats' sides across it looked like a slip).
//
// Slips are reported in the vessel frame; BerthMap (berth_map.hpp) puts them in the world frame
// and tracks them. Deterministic (no random draws); allocates per call (not on the docking path
// of the default configuration).
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/perception/dock_model.hpp"
#include "berth/perception/scan.hpp"
#include "berth/perception/wall_fit.hpp"

#include <optional>
#include <string>
#include <vector>

namespace berth::perception {

struct SurveyConfig {
  double break_gap = 0.6;          ///< neighbouring returns farther apart start a new run (m)
  double split_threshold = 0.3;    ///< a run is split where a return lies this far off its chord (m)
  double inlier_threshold = 0.2;   ///< returns this close to a face's line are its inliers (m)
  int min_face_points = 12;        ///< a face needs this many returns ...
  double min_face_length = 0.7;    ///< ... spread over this length (m): 0.8 before the sixteenth session,
                                   ///< when a 0.77 m piece of the back between a pier tip's shadow and a
                                   ///< moored boat was no face
  int end_trim = 4;                ///< returns left out at each end of a face (Face::end_lo, end_hi)
  double parallel_tolerance = 0.12;  ///< rad: parallel and perpendicular faces
  double min_overlap = 1.0;        ///< side walls overlap along the slip by this (m)
  double back_gap = 0.2;           ///< side walls end this close to the back wall (m)
  double min_back_cover = 0.3;     ///< the back wall shows over this much of the slip's width (m)
  /// A back wall too short for a face of its own: min_back_points returns within back_search (m)
  /// of the side walls' far ends along them, and half inlier_threshold or more from either wall's
  /// line.
  int min_back_points = 8;
  double back_search = 0.4;
  /// ... over this much of the width (m): its direction is the walls' normal, only its offset is
  /// fitted, so less of it than of a face does (0.3 m of S6's back at a corner, 0.1 m of it near the
  /// wall left out).
  double min_short_back_cover = 0.2;
  double max_bridge = 2.5;         ///< a side wall's face may end this short of the back (m) ...
  double bridge_hole = 0.8;        ///< ... where its line's returns go on with no hole longer than this (m)
  /// A moored boat's side (not a slip's side wall) ends at a face across it, its end, seen round
  /// the corner: the end's near corner within boat_corner_reach of the side's last return (m), or
  /// within boat_corner_off_line of the side's line (m) and up to boat_corner_beyond past it (m).
  double boat_corner_reach = 0.45;
  double boat_corner_off_line = 0.15;
  double boat_corner_beyond = 1.0;
  int occupied_min_points = 10;    ///< returns inside a slip, or in its way in, that make it occupied
  double entrance_length = 2.5;    ///< its way in: this far in front of its open face, between its walls (m)
  double occupied_margin = 0.45;   ///< ... at least this far inside its walls and open face (m): 4.5
                                   ///< sigma of the range noise, so a wall's own returns do not count
  double wall_thickness = 0.2;     ///< a guess of a wall's thickness, from an outer face to the inner (m)
  double template_thickness = 0.1; ///< the template's (template.wall_thickness): the centre lies
                                   ///< length/2 - template_thickness/2 before the back face
  SizeBounds size;                 ///< slips outside these are not reported
  /// The entry point, where the controller lines up to go in, lies this far in front of the open
  /// face (m): out in the basin, clear of the neighbours' pier ends.
  double approach_distance = 1.0;
  // Alongside berths (findAlongside): a gap between moored boats along a quay face.
  double min_quay_length = 3.0;      ///< a face this long may be a quay (m): seen between two boats, a gap of a vessel's length or more
  double boat_offset_min = 0.4;      ///< a moored boat's outer side lies this far ...
  double boat_offset_max = 3.0;      ///< ... to this far off the quay face (m)
  double min_gap = 2.0;              ///< gaps shorter than this are not reported (m)
  double alongside_standoff = 1.0;   ///< quay face to the berthed vessel's centre (m): half a beam and a fender's 0.5 m
  /// A tracked alongside berth's quay face, looked for alone (findQuay) where the gap's boats are
  /// out of view: a face this close to the tracked quay line (m) and this parallel to it (rad).
  double quay_gate_offset = 0.3;
  double quay_gate_angle = 0.09;
};

/// A straight wall face in view: its line, the extent of its inliers, which side the sensor is.
struct Face {
  Line2 line;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();  ///< ends of its inliers, a -> b along line.direction(),
                                            ///< grown over the returns that continue it into a corner
  /// Where its returns end along line.direction(), without the outermost `end_trim` on each side: a
  /// wall's end seen along the rays spreads its last returns beyond it by the range noise (the open
  /// end of a slip is measured here).
  double end_lo = 0.0, end_hi = 0.0;
  int count = 0;
  Vec2 toward_sensor = Vec2::Zero();  ///< unit normal pointing from the face to the sensor
  double rms = 0.0;                   ///< of the inliers' distances (m)
  double length() const { return (b - a).norm(); }
  Vec2 mid() const { return 0.5 * (a + b); }
};

/// The straight faces of `points` (vessel frame, in ray order as scanToPoints gives them) seen
/// from a sensor at `sensor`; `angle_increment` (rad) scales the break gap with range.
std::vector<Face> extractFaces(const ScanPoints& points, const Vec2& sensor, double angle_increment,
                               const SurveyConfig& cfg);

/// One face fitted to all of `points` as extractFaces fits each of its pieces (refitted on the
/// inliers, extent, sides), with its own floor of `min_points` inliers over `min_length`: nullopt
/// below it. With `normal` (unit), the face's direction is given and only its offset fitted.
std::optional<Face> fitFace(const std::vector<Vec2>& points, const Vec2& sensor, const SurveyConfig& cfg,
                            int min_points, double min_length, const std::optional<Vec2>& normal = {});

/// One slip as one scan shows it (frame of the points it was found in).
struct SlipObservation {
  Pose2 pose;               ///< centre and berthed heading (towards the back wall)
  double clear_width = 0.0; ///< between the side walls' inner faces (m)
  double length = 0.0;      ///< back wall's inner face to the nearer open end (m)
  bool occupied = false;
  int inside_points = 0;    ///< returns inside it
  int wall_points = 0;      ///< returns of its three faces
  std::array<Segment, 3> faces{};  ///< inner faces seen: left, right, back (WallRole order)
  double rms = 0.0;         ///< largest of its faces' rms (m)
  /// Both side walls and the back seen from inside the slip: the width and the length are
  /// measured, not guessed from an outer face and wall_thickness.
  bool inner_faces = false;
  /// An alongside berth (findAlongside): `pose` at alongside_standoff off the quay face in the
  /// middle of the gap, heading along the quay with the quay to starboard; `length` the gap
  /// between the boats' ends, `clear_width` how far out from the quay the nearer boat reaches;
  /// faces: the gap's ends (quay to a boat's outer corner) and the quay face across it.
  bool alongside = false;
  double standoff = 0.0;  ///< alongside: quay face to `pose` (m)

  /// The template of this slip: half_width to the walls' centre lines for `thickness`, the entry
  /// point `approach` in front of the open face. Alongside: a shallow U, the quay its back wall
  /// and the gap's ends its side walls, the entry `approach` beyond the boats' sides.
  DockTemplate tpl(double thickness, double approach) const;
  /// The dock pose the template goes with: `pose`, or alongside its axis towards the quay
  /// (`pose` turned 90° to starboard; a berthed vessel's heading is the axis + 90°).
  Pose2 dockPose() const;
  Vec2 entry(double approach) const;
  SlipObservation transformed(const Pose2& frame) const;  ///< into frame's parent
};

/// The slips `faces` make, with their occupancy from `points`, best supported first. `scan` (whose
/// points these are, the LiDAR at `mount` in the vessel frame) tells a wall's end from a wall
/// hidden behind something nearer: a side wall whose far end is hidden need not reach the back.
std::vector<SlipObservation> findSlips(const std::vector<Face>& faces, const ScanPoints& points, const ScanView& scan,
                                       const Pose2& mount, const SurveyConfig& cfg);

/// The alongside berths `faces` make: a quay face (>= min_quay_length) with moored boats' outer
/// sides parallel to it, boat_offset_min..max off it on the water side; each gap of >= min_gap
/// between two boats that the quay face spans is a berth, occupied when >= occupied_min_points
/// returns lie in it (0.35 m off the quay face out to the boats' outer sides).
std::vector<SlipObservation> findAlongside(const std::vector<Face>& faces, const ScanPoints& points,
                                           const SurveyConfig& cfg);

/// A tracked alongside berth's quay line as one scan shows it (frame of its points).
struct QuayView {
  Vec2 centroid = Vec2::Zero();      ///< of the returns the line is fitted to
  Vec2 toward_water = Vec2::Zero();  ///< the line's unit normal, away from the quay
  double rms = 0.0;                  ///< of the returns' distances to the line (m)
  double spread = 0.0;               ///< sqrt(12) x their standard deviation along it: the length they cover (m)
  int count = 0;
  /// Standard deviations of the line's offset at its centroid (m) and of its direction (rad): a
  /// line fitted to N returns, residual rms r, over a length L: r / sqrt(N) and r sqrt(12 / N) / L,
  /// twice each, with floors for what the fit does not see.
  double sigmaOffset() const;
  double sigmaAngle() const;
};

/// The quay line of a tracked alongside berth: a line fitted (total least squares, refitted on
/// its inliers) to the returns within quay_gate_offset of the tracked quay line (through
/// `quay_point`, normal `axis` towards the quay) and within half_length - 0.75 m of `quay_point`
/// along it, where the gap shows the quay between the boats; nullopt with fewer than 30 returns
/// over less than 1.5 m, or a line more than quay_gate_angle off the tracked one. From inside the
/// gap, where the boats' outer sides that findAlongside needs are out of view, it still pins the
/// berth's heading and stand-off.
std::optional<QuayView> findQuay(const ScanPoints& points, const Vec2& quay_point, const Vec2& axis,
                                 double half_length, const SurveyConfig& cfg);

/// The gap's ends as one scan shows them, along the quay (the direction `axis` turned +90°) from
/// `quay_point`: either side, the nearest returns out_lo..out_hi off the quay and no farther than
/// `reach` (the moored boats' ends facing the gap); the median of those within 0.4 m of the fifth
/// nearest. nullopt unless both ends show, with 10 returns each or more.
struct GapEnds {
  double lo = 0.0, hi = 0.0;          ///< along the quay from quay_point (m), lo < 0 < hi
  double sigma_lo = 0.0, sigma_hi = 0.0;
};
std::optional<GapEnds> findGapEnds(const ScanPoints& points, const Vec2& quay_point, const Vec2& axis, double out_lo,
                                   double out_hi, double reach);

}  // namespace berth::perception
