// Lossless leaping for a packet of rays at once, with Highway SIMD (one ray per lane).
#pragma once

#include <cstddef>
#include <cstdint>

#include "ray_kernel.hpp"

namespace leapcast::software {

// Rays per packet: a multiple of every vector width Highway may pick here (4, 8 or 16 floats).
inline constexpr int kPacketRays = 16;

// The rays' state in structure-of-arrays form. Lanes [n, kPacketRays) must be empty (i > i1).
struct LeapPacket {
  alignas(64) float ex[kPacketRays], ey[kPacketRays], ez[kPacketRays];
  alignas(64) float dx[kPacketRays], dy[kPacketRays], dz[kPacketRays];
  alignas(64) float inv_x[kPacketRays], inv_y[kPacketRays], inv_z[kPacketRays];  // inv_axis_advance
  alignas(64) int32_t i[kPacketRays], i1[kPacketRays];
  // Out: what the trips taken here add to each ray's counters.
  alignas(64) int32_t iterations[kPacketRays], leaps[kPacketRays], ds_leaps[kPacketRays],
      samples[kPacketRays], skipped[kPacketRays];
};

// Rays in structure-of-arrays form anywhere in memory: `count` of them (a multiple of
// kPacketRays), every array 64-byte aligned. With shared_eye, all rays start at ex[0], ey[0],
// ez[0].
struct LeapRays {
  const float *ex, *ey, *ez, *dx, *dy, *dz, *inv_x, *inv_y, *inv_z;
  int32_t* i;
  const int32_t* i1;
  int32_t *iterations, *leaps, *ds_leaps, *samples, *skipped;
  size_t count = 0;
  bool shared_eye = false;
  uint64_t* trips = nullptr;  // if set, the vector trips taken are added to it (the roofline's)
};
inline LeapRays view(LeapPacket& p) {
  return {p.ex,
          p.ey,
          p.ez,
          p.dx,
          p.dy,
          p.dz,
          p.inv_x,
          p.inv_y,
          p.inv_z,
          p.i,
          p.i1,
          p.iterations,
          p.leaps,
          p.ds_leaps,
          p.samples,
          p.skipped,
          size_t(kPacketRays),
          false};
}

// Runs each ray through the trips of RayWalker<..., LeapMode::kLossless, ...>::step that need no
// sample: leaps, and samples its cell distance already calls transparent. A ray stops at its
// first trip whose cell touches a possibly visible voxel (that trip is not taken: the scalar
// walker resumes there and samples) or past i1. Positions, leap lengths and counts are the scalar
// walker's, operation for operation in IEEE single precision, so resuming the walker gives the
// image and the counters it would give alone.
//
// Why: each leap depends on the cell distance it has just loaded, so one ray is a chain of
// dependent loads and conversions; a vector of rays runs as many chains in the same latency.
//
// Needs every padded grid to have fewer than kPacketMaxCells cells (32-bit byte offsets into the
// 2-byte Ds grid); the caller checks.
inline constexpr size_t kPacketMaxCells = size_t(1) << 30;
void leap_packet(const FrameConstants& f, const LeapRays& p);
inline void leap_packet(const FrameConstants& f, LeapPacket& p) {
  leap_packet(f, view(p));
}

// The instruction set Highway dispatched to on this machine (for the stats).
const char* leap_packet_target();

}  // namespace leapcast::software
