// The whole lossless-leap walk of a batch of rays in SIMD lanes, wall samples included.
#pragma once

#include <cstddef>
#include <cstdint>

#include "leapcast/lighting.hpp"
#include "ray_kernel.hpp"

namespace leapcast::software {

// Rays per batch: one 16 x 16 tile. More rays than lanes, so that a lane whose ray ends takes the
// next one and the lanes stay busy until the batch runs dry.
inline constexpr int kWalkBatch = 256;

// One batch in structure-of-arrays form. In: each ray as RayWalker::start sees it (the eye is the
// frame's), and in samples, leaps, ds_leaps and skipped the counts of the iterations it took
// before the walk (leap_packet's; zero if none). Out: what RayWalker::result would report for it.
struct WalkBatch {
  int n = 0;
  alignas(64) float dx[kWalkBatch], dy[kWalkBatch], dz[kWalkBatch];
  alignas(64) float wx[kWalkBatch], wy[kWalkBatch], wz[kWalkBatch];
  alignas(64) float inv_x[kWalkBatch], inv_y[kWalkBatch], inv_z[kWalkBatch];  // inv_axis_advance
  alignas(64) int32_t i0[kWalkBatch], i1[kWalkBatch];

  alignas(64) float r[kWalkBatch], g[kWalkBatch], b[kWalkBatch], a[kWalkBatch];
  alignas(64) float hit_t[kWalkBatch];
  alignas(64) int32_t first_dense[kWalkBatch];
  alignas(64) int32_t iterations[kWalkBatch], samples[kWalkBatch], shaded[kWalkBatch],
      leaps[kWalkBatch], ds_leaps[kWalkBatch], skipped[kWalkBatch];
  alignas(64) int32_t hit[kWalkBatch], terminated[kWalkBatch];
  // Out: the walk's vector trips (one per loop pass over all lanes), and of those the ones where
  // some lane could leap (its cell distance was read), some lane's cell was dense (its alpha was
  // looked up) and some lane shaded (colour, and with Phong the specular table). They price a
  // frame in gathers for the roofline (`leapcast bench --roofline`, docs/performance.md).
  uint64_t trips = 0, trips_open = 0, trips_dense = 0, trips_shade = 0;
  // Out: the corner gathers the walk issued, in vectors of eight corners (two a trip without the
  // cell register, walk_step-inl.h; fewer with it).
  uint64_t corner_vectors = 0;
};

// What ray_directions needs of a frame: the camera basis and the geometry of make_ray
// (software_renderer.cpp), in the same precision.
struct RaySetup {
  double forward[3], right[3], up[3];
  double inv_spacing[3];
  float eye[3];  // padded index space, as the rays store it
  float lo[3], hi[3];
  float step = 0.25f;
  int max_index = 1 << 24;
};

// The part of make_ray before settle_indices for the rays whose screen coordinates are (sx[k],
// sy[k]), k < n (detail::screen_x and screen_y of their pixels, which the caller keeps in
// per-column and per-row tables), in SIMD lanes of doubles: each ray's direction (b.dx.., b.wx..),
// its inv_axis_advance (b.inv_x..) and its cut [tmin, tmax] of the support box, empty (tmin > tmax)
// when a zero direction component leaves the ray outside. The same IEEE double operations in the
// same order as make_ray, so the rays are the same. Where settle_indices would end at its first
// tests (both rounded ends inside, their outer neighbours not), it also writes b.i0, b.i1 and
// settled[k] = 1; the other rays are left to settle_indices. sx and sy are read in whole vectors:
// pad them to a multiple of 8 (kWalkBatch is).
void ray_directions(const RaySetup& s, const double* sx, const double* sy, int n, WalkBatch& b,
                    double* tmin, double* tmax, int32_t* settled);

// Walks every ray of the batch as RayWalker<S, Gradient::kCentral, M, ert> would, M being
// LeapMode::kLossless (`lossless`) or LeapMode::kPure with the cell test (pure, and the Z-buffer
// method's rays from their start), one ray per lane: leaps, cell-distance skips, occupancy tests,
// trilinear samples, classification, shading and compositing are the scalar walker's IEEE
// single-precision operations in the same order, so the pixels and every counter are bit for bit
// the same. Lossless rays should have taken their leap trips up to the first sample already
// (leap_packet): a lane pays for a sample's gathers whenever any lane samples.
//
// Why: the scalar walker is a chain of data-dependent branches (leap or sample, transparent or
// not, shaded or not, done or not), each decided only after the loads it depends on. Lanes
// replace the branches by masks, and pay in gathers instead (docs/performance.md).
//
// The central gradient only (Gradient::kCell reads the corners differently); `eye` in padded
// index space. Needs every padded grid to have fewer than kPacketMaxCells cells (leap_packet.hpp).
void packet_walk(const FrameConstants& f, const float eye[3], Shading shading, bool ert,
                 bool lossless, WalkBatch& batch);

// The lanes of one vector trip as packet_walk runs on this CPU (its instruction set is
// leap_packet_target()'s).
size_t packet_walk_lanes();

}  // namespace leapcast::software
