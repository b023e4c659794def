// bdl::dem contact geometry — the narrow phase of the native DEM.
//
// All inputs and outputs are in the world frame, SI (m, m^2). Polygons are
// convex and counter-clockwise (as `Shape` guarantees). Every function
// describes the contact of a first body A with a second body B:
//
//  * `normal` is a unit vector pointing from A to B; the force that pushes B
//    away from A is along +normal;
//  * `point` is the contact point;
//  * `overlap` is the normal overlap (m), positive when the bodies overlap.
//
// Polygon-polygon (and polygon-half-plane): the overlap polygon is found by
// Sutherland-Hodgman clipping of A by the edges of B. Its boundary consists
// of a chain of A's boundary (lying inside B) and a chain of B's boundary
// (lying inside A), meeting at two boundary intersection points; the chord
// joins them. Then normal is perpendicular to the chord, point is the chord's
// midpoint, overlap = overlap area / chord length. When the overlap is not of
// that form (one body inside the other, or the boundaries cross more than
// twice, which needs overlaps of the order of the grain size) the contact is
// marked `fallback`: normal along the line of centres, overlap = area /
// (width of the overlap polygon across that normal), point = centroid of the
// overlap polygon.
// In the two-crossing case the contact is computed from the overlap
// polygon as its crossing edges give it (`CrossingEdges`): the two crossing
// points, found on A's edges, and the vertices between them. A caller that
// keeps those edges from the last step skips the clipping while they hold.
//
// Discs are analytic. Disc-disc: overlap = r_A + r_B - distance, normal along
// the line of centres. Disc-polygon and disc-half-plane: overlap = r minus the
// signed distance from the disc centre to the polygon (negative inside it),
// normal along the shortest line between the centre and the polygon boundary.
// For a disc the penetration depth is used instead of area/chord because the
// two agree for a flat face against a flat face, which is what area/chord
// reproduces for polygons, while area/chord of two circular caps is only 2/3
// of the depth for small overlaps and would make disc assemblies softer than
// the stated stiffness. The contact point of a disc contact is the midpoint of
// the penetration segment (between the two surfaces along the normal).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bdl/dem/geometry.hpp"

namespace bdl::dem {

struct ContactGeometry {
  bool touching = false;  // overlap area (or depth) strictly positive
  bool fallback = false;  // see the header comment
  Vec2 normal;            // unit, A -> B
  Vec2 point;             // m
  double overlap = 0;     // m, normal overlap
  double area = 0;        // m^2, overlap area (0 for analytic disc contacts)
  double chord = 0;       // m, chord length (0 for analytic disc contacts)
  Vec2 chord_start, chord_end;  // the two boundary intersection points (polygons)
};

// Reusable buffers of the clipping, so that the hot loop does not allocate.
// One per thread; the content (and size) between calls means nothing.
struct ClipScratch {
  struct Vertex {
    Vec2 p;
    int tag;  // which edge arrives at this vertex: 0..nA-1 from A, nA.. from B
  };
  std::vector<Vertex> a, b;
  std::vector<double> d;  // inside values of one clipping step
};

// The convex overlap polygon of A and B (counter-clockwise; empty if none).
std::vector<Vec2> overlap_polygon(std::span<const Vec2> a, std::span<const Vec2> b);

// Polygon A (centroid ca) and polygon B (centroid cb); the centroids are used
// only by the fallback.
ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch);
ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb);

// What a caller that steps many pairs knows already (`World` keeps it per
// grain): radius_a bounds |v - ca| over A's vertices (< 0: unknown), and the
// polygon_extent2 of A and B. The contact is the same as without them, to
// the bit; the radius only lets the clipping skip B's edges that cannot cut A.
struct PolygonPairHints {
  double radius_a = -1;  // m
  double extent2_a = 0;  // m^2
  double extent2_b = 0;  // m^2
};
ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch, const PolygonPairHints& hints);

// The edges at the two crossings of a two-crossing overlap (A's edge k runs
// from its vertex k to k + 1, B's likewise): A's boundary enters B where A's
// edge `a_enter` crosses B's edge `b_enter`, and leaves it where `a_leave`
// crosses `b_leave`. From one step to the next they rarely change, and when
// they are known the overlap polygon follows from them and the few vertices
// between the crossings, after a test that they still are the crossing
// edges (exact up to roundoff; see contact.cpp), instead of from clipping.
// A two-crossing contact is computed from its crossing edges whether they
// were known or found by clipping (the clipped polygon serves only when the
// test refuses the edges the clipping found, in overlaps that are a sizeable
// part of a grain), so it does not depend on whether they were known.
struct CrossingEdges {
  static constexpr std::uint8_t kNone = 255;
  static constexpr int kMaxVertices = 254;  // larger polygons are always clipped
  std::uint8_t a_enter = kNone, b_enter = kNone, a_leave = kNone, b_leave = kNone;
  bool known() const { return a_enter != kNone; }
};
// `edges` is read (if known) and set to the edges of this contact (unknown
// when it has not two crossings, or there is no overlap).
ContactGeometry polygon_polygon(std::span<const Vec2> a, Vec2 ca, std::span<const Vec2> b, Vec2 cb,
                                ClipScratch& scratch, const PolygonPairHints& hints, CrossingEdges& edges);

// Square of the larger side of the polygon's axis-aligned bounding box (m^2):
// the scale of the clipping's roundoff thresholds.
double polygon_extent2(std::span<const Vec2> a);

ContactGeometry disc_disc(Vec2 ca, double ra, Vec2 cb, double rb);
// Polygon A and disc B; for a disc first, swap and negate the normal.
ContactGeometry polygon_disc(std::span<const Vec2> a, Vec2 cb, double rb);

// The half-plane {x : dot(x - wall_point, wall_normal) < 0} (the wall, body A)
// against polygon B (centroid cb) or disc B. wall_normal is unit and points
// to the side where grains are; the contact normal is wall_normal.
ContactGeometry halfplane_polygon(Vec2 wall_point, Vec2 wall_normal, std::span<const Vec2> b, Vec2 cb,
                                  ClipScratch& scratch);
ContactGeometry halfplane_disc(Vec2 wall_point, Vec2 wall_normal, Vec2 cb, double rb);

}  // namespace bdl::dem
