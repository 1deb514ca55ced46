// The step's status flags: the same bits as swmr.types.Status (enum.auto() order).
#pragma once

#include <cstdint>

namespace swmr {

using Status = std::uint32_t;

namespace status {
inline constexpr Status NONE = 0;
inline constexpr Status UNCONSTRAINED = 1u << 0;
inline constexpr Status PROJECTED = 1u << 1;
inline constexpr Status DROPPED_WHEEL = 1u << 2;
inline constexpr Status RELAXED = 1u << 3;
inline constexpr Status SINGULAR_ZONE = 1u << 4;
inline constexpr Status SIDE_SWITCHED = 1u << 5;
inline constexpr Status ICR_AT_HIP = 1u << 6;
inline constexpr Status STEER_CLAMPED = 1u << 7;
inline constexpr Status COMMAND_REJECTED = 1u << 8;
inline constexpr Status COMMAND_STALE = 1u << 9;
inline constexpr Status COMMAND_SATURATED = 1u << 10;
inline constexpr Status MEASUREMENT_FAULT = 1u << 11;
inline constexpr Status NUMERIC_OVERFLOW = 1u << 12;
inline constexpr Status MEASUREMENT_INCONSISTENT = 1u << 13;
inline constexpr Status ENCODER_FROZEN = 1u << 14;
inline constexpr Status MEASUREMENT_WRAPPED = 1u << 15;
inline constexpr Status MEASUREMENT_TIMEOUT = 1u << 16;
inline constexpr Status DRIVE_SCALED = 1u << 17;
inline constexpr Status DRIVE_CLAMPED = 1u << 18;
inline constexpr Status STEER_LIMITED = 1u << 19;
inline constexpr Status TRANSLATION = 1u << 20;
inline constexpr Status STEER_UNWINDING = 1u << 21;
inline constexpr Status TWIST_STALLED = 1u << 22;
inline constexpr Status STEER_BEYOND_STOP = 1u << 23;
}  // namespace status

}  // namespace swmr
