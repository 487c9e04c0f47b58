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

namespace demla::compare {

// "0 s", "42 s", "3 min 05 s", "2 h 10 min"; "?" for a negative or non-finite time.
std::string format_duration(double seconds);

// elapsed_s x (total - done) / done; 0 once done >= total; nothing when done <= 0 or an input
// is not finite.
std::optional<double> eta_from_fraction(double done, double total, double elapsed_s);

// value(t) = value0 exp(-k t) through (0, value0) and (elapsed_s, value): the time left until
// it reaches target, ln(value / target) / k; 0 once value <= target; nothing when value has
// not fallen (value >= value0), elapsed_s <= 0 or an input is not positive and finite.
std::optional<double> eta_to_threshold(double value0, double value, double target, double elapsed_s);

// "ETA 3 min 05 s", or "ETA unknown" for nothing.
std::string eta_text(const std::optional<double>& seconds);

// "1 failure", "2 failures", "0 failures": the count and its noun in agreement (plural:
// singular + "s" unless given).
std::string counted(std::size_t n, std::string_view singular, std::string_view plural = {});

}  // namespace demla::compare
