#pragma once
// Progress lines of long commands (demla cliff, calibrate, compare): durations as text, the
// time left (ETA) estimated from what is known, and counts with their noun in agreement.
//  - eta_from_fraction: a task with a known total (steps of a stage bounded by steps or time,
//    jobs of a pool) at the rate so far: elapsed x (total - done) / done.
//  - eta_to_threshold: a quantity that decays towards a target (a stage waiting for the
//    unbalanced-force ratio to fall below its threshold), taken as exponential between its
//    value at the start and now: the time for the same rate of decay to reach the target.
// Each gives nothing when the data say nothing (no progress yet, no decay yet).
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "demla/experiments/driver.hpp"

namespace demla::compare {

// "0 s", "42 s", "3 min 05 s", "2 h 10 min"; "?" for a negative or non-finite time.
std::string format_duration(double seconds);

// The time left (demla/experiments/driver.hpp, where the staged-run driver uses them).
using dem::eta_from_fraction;
using dem::eta_to_threshold;

// "ETA 3 min 05 s", or "ETA unknown" for nothing.
std::string eta_text(const std::optional<double>& seconds);

// "1 failure", "2 failures", "0 failures": the count and its noun in agreement (plural:
// singular + "s" unless given).
std::string counted(std::size_t n, std::string_view singular, std::string_view plural = {});

}  // namespace demla::compare
