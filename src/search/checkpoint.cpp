#include "search/checkpoint.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "ncp/error.hpp"

namespace ncp::detail {
namespace {

using nlohmann::json;

json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json();
}

json to_json(const AgentState& s) {
  json curve = json::array();
  for (const auto& p : s.curve)
    curve.push_back({p.iteration, p.objective,
                     std::isnan(p.evaluation) ? json() : json(p.evaluation), p.running_mean,
                     p.elapsed_seconds, p.environment_steps, p.running_mean_return, p.restarts});
  return {
      {"version", kCheckpointVersion},
      {"agent", s.agent},
      {"iteration", s.iteration},
      {"theta", s.theta},
      {"objective", s.objective},
      {"counts", s.counts},
      {"stall", s.stall},
      {"estimates", s.estimates},
      {"estimate_sum", s.estimate_sum},
      {"return_sum", s.return_sum},
      {"random",
       {{"words", s.random.words}, {"spare", s.random.spare}, {"has_spare", s.random.has_spare}}},
      {"environment_steps", s.environment_steps},
      {"elapsed_seconds", s.elapsed_seconds},
      {"stopped_solved", s.stopped_solved},
      {"elite_theta", s.elite_theta},
      {"elite_evaluation", finite_or_null(s.elite_evaluation)},
      {"run_best_evaluation", finite_or_null(s.run_best_evaluation)},
      {"window_iteration", s.window_iteration},
      {"window_evaluation", finite_or_null(s.window_evaluation)},
      {"restarts", s.restarts},
      {"confirmations", s.confirmations},
      {"rejected_early", s.rejected_early},
      {"seed_set", s.seed_set},
      {"seed_set_age", s.seed_set_age},
      {"first_success_iteration", s.first_success_iteration},
      {"first_success_steps", s.first_success_steps},
      {"restart_withheld_iteration", s.restart_withheld_iteration},
      {"curve", curve}};
}

// A network's noise and the success rule's step scale, only where they are used (the other
// checkpoints stay as they were).
json to_json_with_step_sizes(const AgentState& s) {
  json j = to_json(s);
  if (s.noise > 0) j["noise"] = s.noise;
  if (s.step_scale != 1) j["step_scale"] = s.step_scale;
  return j;
}

// FNV-1a over the checkpoint's text without its checksum: a flipped bit or a hand edit is
// caught before the run continues from it.
std::string content_checksum(const json& content) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : content.dump()) hash = (hash ^ c) * 0x100000001b3ULL;
  return fmt::format("{:016x}", hash);
}

// Typed, range-checked access: a value of the wrong JSON type or out of its range is an
// error naming it, never a conversion (a double 1e300 read as an int is undefined behaviour).
const json& field(const json& j, std::string_view key) {
  if (!j.is_object()) throw Error("not a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) throw Error(fmt::format("missing '{}'", key));
  return *it;
}

std::int64_t integer(const json& v, std::string_view what, std::int64_t lowest,
                     std::int64_t highest) {
  const auto out_of_range = [&](const std::string& shown) {
    return Error(fmt::format("{} = {} is outside {}..{}", what, shown, lowest, highest));
  };
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(highest)) throw out_of_range(fmt::format("{}", u));
    return static_cast<std::int64_t>(u);
  }
  if (!v.is_number_integer()) throw Error(fmt::format("{} must be an integer", what));
  const auto i = v.get<std::int64_t>();
  if (i < lowest || i > highest) throw out_of_range(fmt::format("{}", i));
  return i;
}

int integer_field(const json& j, std::string_view key, std::int64_t lowest, std::int64_t highest) {
  return static_cast<int>(integer(field(j, key), key, lowest, highest));
}

std::uint64_t unsigned_value(const json& v, std::string_view what) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0)
    return static_cast<std::uint64_t>(v.get<std::int64_t>());
  throw Error(fmt::format("{} must be an unsigned integer", what));
}

double real(const json& v, std::string_view what) {
  if (!v.is_number()) throw Error(fmt::format("{} must be a number", what));
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(fmt::format("{} must be finite", what));
  return d;
}

double real_field(const json& j, std::string_view key) {
  return real(field(j, key), key);
}

// null (none yet) -> `none`.
double real_or(const json& v, std::string_view what, double none) {
  return v.is_null() ? none : real(v, what);
}

bool boolean(const json& v, std::string_view what) {
  if (!v.is_boolean()) throw Error(fmt::format("{} must be true or false", what));
  return v.get<bool>();
}

const json& array(const json& v, std::string_view what) {
  if (!v.is_array()) throw Error(fmt::format("{} must be an array", what));
  return v;
}

// Empty only when `may_be_empty`; otherwise the circuit's parameter vector, in its bounds.
std::vector<double> parameters(const json& v, std::string_view what,
                               const std::vector<Bounds>& bounds, bool may_be_empty) {
  const auto& a = array(v, what);
  std::vector<double> theta;
  if (a.empty() && may_be_empty) return theta;
  if (a.size() != bounds.size())
    throw Error(
        fmt::format("{} has {} parameters, the policy has {}", what, a.size(), bounds.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double x = real(a[i], fmt::format("{}[{}]", what, i));
    const auto& b = bounds[i];
    if (!b.contains(x))
      throw Error(
          fmt::format("{}[{}] = {} is outside its bounds [{}, {}]", what, i, x, b.lower, b.upper));
    theta.push_back(x);
  }
  return theta;
}

constexpr std::int64_t kMaxInt = std::numeric_limits<int>::max();
constexpr std::int64_t kMaxInt64 = std::numeric_limits<std::int64_t>::max();

AgentState agent_from_json(const json& j, const Task& task, const Trainable& initial, int agent,
                           int iterations) {
  AgentState s;
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  s.agent = integer_field(j, "agent", 0, kMaxInt);
  if (s.agent != agent)
    throw Error(fmt::format("it belongs to agent {}, not to agent {}", s.agent, agent));
  s.iteration = integer_field(j, "iteration", 0, iterations);
  const auto layout = initial.parameter_bounds();
  s.theta = parameters(field(j, "theta"), "theta", layout, false);
  if (initial.is_network()) {
    s.noise = real_field(j, "noise");
    if (!(s.noise >= task.search.network_noise_floor && s.noise <= task.search.network_noise_cap))
      throw Error(fmt::format("noise = {} is outside [{}, {}]", s.noise,
                              task.search.network_noise_floor, task.search.network_noise_cap));
  }
  if (j.contains("step_scale")) {
    s.step_scale = real_field(j, "step_scale");
    const auto& search = task.search;
    if (!search.adapts_steps())
      throw Error(fmt::format("step_scale = {} but the task's search.step_success_rate is off",
                              s.step_scale));
    if (!(s.step_scale >= search.step_scale_min && s.step_scale <= search.step_scale_max))
      throw Error(fmt::format("step_scale = {} is outside [{}, {}]", s.step_scale,
                              search.step_scale_min, search.step_scale_max));
  }
  s.objective = real_field(j, "objective");
  const auto& counts = array(field(j, "counts"), "counts");
  if (counts.size() != s.counts.size())
    throw Error(fmt::format("counts has {} entries, not {}", counts.size(), s.counts.size()));
  for (int k = 0; k < kScheduledKinds; ++k) {
    const auto& schedule = task.search.schedule[k];
    const int highest = std::max(schedule.cap, schedule.start);
    s.counts[k] = static_cast<int>(integer(counts[k], fmt::format("counts[{}]", k), 0, highest));
  }
  s.stall = integer_field(j, "stall", 0, task.search.stall_limit);
  s.estimates = unsigned_value(field(j, "estimates"), "estimates");
  // Absent from checkpoints written before early rejection: none were stopped early.
  if (j.contains("rejected_early"))
    s.rejected_early = unsigned_value(j["rejected_early"], "rejected_early");
  if (s.rejected_early > s.estimates)
    throw Error("rejected_early counts more estimates than were made");
  if (j.contains("seed_set")) s.seed_set = unsigned_value(j["seed_set"], "seed_set");
  if (j.contains("seed_set_age"))
    s.seed_set_age = integer_field(j, "seed_set_age", 0, task.search.stall_limit);
  s.estimate_sum = real_field(j, "estimate_sum");
  s.return_sum = real_field(j, "return_sum");
  const auto& r = field(j, "random");
  const auto& words = array(field(r, "words"), "random.words");
  if (words.size() != 4) throw Error("random.words must have 4 entries");
  for (int i = 0; i < 4; ++i) s.random.words[i] = unsigned_value(words[i], "random.words");
  const auto& w = s.random.words;
  if ((w[0] | w[1] | w[2] | w[3]) == 0) throw Error("the random state is all zero");
  s.random.spare = real(field(r, "spare"), "random.spare");
  s.random.has_spare = boolean(field(r, "has_spare"), "random.has_spare");
  s.environment_steps = integer(field(j, "environment_steps"), "environment_steps", 0, kMaxInt64);
  s.elapsed_seconds = real_field(j, "elapsed_seconds");
  if (s.elapsed_seconds < 0) throw Error("elapsed_seconds is negative");
  // Checkpoints from before 2026-12-24 have no stopped_solved but "finished": whether the
  // budget was spent then, which the iteration says (read for its type, not kept).
  if (j.contains("finished")) boolean(j["finished"], "finished");
  if (j.contains("stopped_solved"))
    s.stopped_solved = boolean(j["stopped_solved"], "stopped_solved");
  if (s.stopped_solved && !task.search.stop_when_solved)
    throw Error("stopped_solved is set, but the run does not stop when solved");
  s.elite_theta = parameters(field(j, "elite_theta"), "elite_theta", layout, true);
  s.elite_evaluation = real_or(field(j, "elite_evaluation"), "elite_evaluation", kNone);
  s.run_best_evaluation = real_or(field(j, "run_best_evaluation"), "run_best_evaluation", kNone);
  s.window_iteration = integer_field(j, "window_iteration", 0, s.iteration);
  s.window_evaluation = real_or(field(j, "window_evaluation"), "window_evaluation", kNone);
  s.restarts = integer_field(j, "restarts", 0, kMaxInt);
  // Checkpoints from before the confirmation of evaluations have none.
  if (j.contains("confirmations")) s.confirmations = integer_field(j, "confirmations", 0, kMaxInt);
  s.first_success_iteration = integer_field(j, "first_success_iteration", -1, s.iteration);
  s.first_success_steps =
      integer(field(j, "first_success_steps"), "first_success_steps", -1, s.environment_steps);
  // Absent from checkpoints written before 2026-12-23.
  if (j.contains("restart_withheld_iteration"))
    s.restart_withheld_iteration = integer_field(j, "restart_withheld_iteration", -1, s.iteration);
  const auto& curve = array(field(j, "curve"), "curve");
  for (std::size_t i = 0; i < curve.size(); ++i) {
    const auto& p = curve[i];
    const auto what = [&](int k) { return fmt::format("curve[{}][{}]", i, k); };
    if (!p.is_array() || p.size() != 8)
      throw Error(fmt::format("curve[{}] must be an array of 8 values", i));
    CurvePoint c;
    c.iteration = static_cast<int>(integer(p[0], what(0), 0, s.iteration));
    c.objective = real(p[1], what(1));
    c.evaluation = p[2].is_null() ? std::nan("") : real(p[2], what(2));
    c.running_mean = real(p[3], what(3));
    c.elapsed_seconds = real(p[4], what(4));
    c.environment_steps = integer(p[5], what(5), 0, s.environment_steps);
    c.running_mean_return = real(p[6], what(6));
    c.restarts = static_cast<int>(integer(p[7], what(7), 0, s.restarts));
    s.curve.push_back(c);
  }
  return s;
}

}  // namespace

std::string format_checkpoint(const AgentState& state) {
  json checkpoint = to_json_with_step_sizes(state);
  checkpoint["checksum"] = content_checksum(checkpoint);
  return checkpoint.dump() + "\n";
}

AgentState parse_checkpoint(std::string_view text, std::string_view source, const Task& task,
                            const Trainable& initial, int agent, int iterations) {
  try {
    json j = json::parse(text);
    if (!j.is_object()) throw Error("not a JSON object");
    const auto version = j.find("version");
    if (version == j.end() || !version->is_number_integer() ||
        version->get<std::int64_t>() != kCheckpointVersion)
      throw Error(fmt::format(
          "checkpoint version {} was written by another version of ncp (this one reads version "
          "{}); start a new run",
          version == j.end() ? "(none)" : version->dump(), kCheckpointVersion));
    const auto checksum = j.find("checksum");
    const std::string recorded =
        checksum != j.end() && checksum->is_string() ? checksum->get<std::string>() : "";
    j.erase("checksum");
    if (recorded != content_checksum(j))
      throw Error("checksum mismatch: the file was changed or damaged since ncp wrote it");
    return agent_from_json(j, task, initial, agent, iterations);
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: corrupt checkpoint: {}", source, e.what()));
  } catch (const Error& e) {
    throw Error(fmt::format("{}: corrupt checkpoint: {}", source, e.what()));
  }
}

}  // namespace ncp::detail
