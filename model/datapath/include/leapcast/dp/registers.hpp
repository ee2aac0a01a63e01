// FrameRegs <-> device register writes, with the offsets and field masks of the generated map.
// The hardware driver writes these; the SystemC register target decodes them back.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "leapcast/dp/frame.hpp"

namespace leapcast::dp {

uint32_t pack_flags(const FrameFlags& flags);
// Throws std::invalid_argument for a reserved SHADING or LEAP encoding.
FrameFlags unpack_flags(uint32_t word);

// (offset, value) pairs for every register FrameRegs covers, in offset order.
std::vector<std::pair<uint32_t, uint32_t>> frame_register_writes(const FrameRegs& regs);
// The inverse: reads each register through `read(offset)`.
FrameRegs frame_regs_from_registers(const std::function<uint32_t(uint32_t)>& read);

}  // namespace leapcast::dp
