#include "host/reference/parity.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "host/core/checkpoint.h"
#include "host/core/hdf5_file.h"
#include "host/core/hdf5_probe.h"

namespace oanet::reference {
namespace {

std::vector<float> to_float(const std::vector<double>& v) { return {v.begin(), v.end()}; }

// A fixture's numbers are input: a NaN in it would make a group FAIL (exit 1) as if the model
// were wrong, an Inf tolerance would make every group pass. Both are a bad file (exit 3).
const std::vector<double>& finite(const Hdf5File& file, const std::string& object,
                                  const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i)
    OANET_CHECK(std::isfinite(values[i]), file.path(), ": '", object, "' element ", i, " is ",
                values[i], ", not finite (the fixture is corrupt)");
  return values;
}

std::vector<double> read_finite(const Hdf5File& file, const std::string& dataset,
                                const std::vector<std::int64_t>& shape) {
  return finite(file, dataset, file.read<double>(dataset, shape).data);
}

double finite_attribute(const Hdf5File& file, const std::string& object,
                        const std::string& name) {
  const double value = file.read_attribute_double(object, name);
  OANET_CHECK(std::isfinite(value), file.path(), ": attribute '", name, "' of '", object,
              "' is ", value, ", not finite (the fixture is corrupt)");
  return value;
}

Batch read_batch(const Hdf5File& file, const ModelConfig& config, std::int64_t b,
                 std::int64_t n) {
  Batch batch;
  batch.batch = b;
  batch.points = n;
  batch.side_channels = config.side_channels;
  batch.xs = to_float(read_finite(file, "inputs/xs", {b, 1, n, 4}));
  // +Inf is a legal "far" episym label, as in the dumps; NaN is not.
  const std::vector<double> ys = file.read<double>("inputs/ys", {b, n, 1}).data;
  for (std::size_t i = 0; i < ys.size(); ++i)
    OANET_CHECK(!std::isnan(ys[i]), file.path(), ": 'inputs/ys' element ", i,
                " is NaN (the fixture is corrupt)");
  batch.ys = to_float(ys);
  if (config.side_channels > 0)
    batch.sides = to_float(read_finite(file, "inputs/sides", {b, n, config.side_channels}));
  batch.Rs = to_float(read_finite(file, "inputs/Rs", {b, 3, 3}));
  batch.ts = to_float(read_finite(file, "inputs/ts", {b, 3, 1}));
  batch.virt = to_float(read_finite(file, "inputs/virtPts", {b, kVirtualPoints, 4}));
  return batch;
}

std::vector<StageOutput> read_outputs(const Hdf5File& file, const std::string& group, int stages,
                                      std::int64_t b, std::int64_t n) {
  std::vector<StageOutput> out(stages);
  for (int i = 0; i < stages; ++i) {
    out[i].logits = read_finite(file, group + "/logits_" + std::to_string(i), {b, n});
    out[i].e_hat = read_finite(file, group + "/e_hat_" + std::to_string(i), {b, 9});
  }
  return out;
}

// One table's tensors from |group|/<name> into a flat arena of that table's layout.
std::vector<double> read_arena(const Hdf5File& file, const std::string& group,
                               const TensorTable& table) {
  std::vector<double> arena(table.total_size());
  for (const TensorSpec& spec : table.specs()) {
    const std::vector<double> t = read_finite(file, group + "/" + spec.name, spec.shape);
    std::copy(t.begin(), t.end(), arena.begin() + spec.offset);
  }
  return arena;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// max|a − b| / max(max|b|, floor); infinite on NaN or a size mismatch.
double relative_error(const double* a, const double* b, std::size_t n, double floor = 0) {
  double diff = 0, scale = floor;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::abs(a[i] - b[i]);
    if (!(d == d)) return INFINITY;
    diff = std::max(diff, d);
    scale = std::max(scale, std::abs(b[i]));
  }
  return scale == 0 ? diff : diff / scale;
}

double relative_error(const std::vector<double>& a, const std::vector<double>& b,
                      double floor = 0) {
  if (a.size() != b.size()) return INFINITY;
  return relative_error(a.data(), b.data(), a.size(), floor);
}

// E up to sign, the sign chosen per sample.
double e_hat_error(const std::vector<double>& ours, const std::vector<double>& reference) {
  if (ours.size() != reference.size()) return INFINITY;
  std::vector<double> aligned(ours);
  for (std::size_t s = 0; s + 9 <= ours.size(); s += 9) {
    double plus = 0, minus = 0;
    for (int k = 0; k < 9; ++k) {
      plus = std::max(plus, std::abs(ours[s + k] - reference[s + k]));
      minus = std::max(minus, std::abs(ours[s + k] + reference[s + k]));
    }
    if (minus < plus)
      for (int k = 0; k < 9; ++k) aligned[s + k] = -ours[s + k];
  }
  return relative_error(aligned, reference);
}

double scalar_error(double ours, double reference) {
  const double d = std::abs(ours - reference);
  if (!(d == d)) return INFINITY;
  return reference == 0 ? d : d / std::abs(reference);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

template <class Error>
double stage_max(const std::vector<StageOutput>& ours, const std::vector<StageOutput>& reference,
                 Error error) {
  if (ours.size() != reference.size()) return INFINITY;
  double e = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) e = std::max(e, error(ours[i], reference[i]));
  return e;
}

double losses_error(const ParityFixture& fixture, const StepReport& step) {
  if (step.stages.size() != fixture.losses.size()) return INFINITY;
  double e = scalar_error(step.loss_total, fixture.loss_total);
  for (std::size_t i = 0; i < fixture.losses.size(); ++i) {
    const StageLosses &a = step.stages[i], &b = fixture.losses[i];
    for (double x : {scalar_error(a.classif, b.classif), scalar_error(a.geo, b.geo),
                     scalar_error(a.l2, b.l2), scalar_error(a.precision, b.precision),
                     scalar_error(a.recall, b.recall), scalar_error(a.loss, b.loss)})
      e = std::max(e, x);
  }
  return e;
}

// The whole fixture; ParityFixture::load runs it in a child process first where the file has no
// checksum (host/core/hdf5_probe.h).
ParityFixture read_fixture(const std::string& path) {
  ParityFixture f;
  f.path = path;
  const FixtureModel model = load_fixture_params(path);
  f.config = model.config;
  f.state = model.state;
  const Hdf5File file(path, Hdf5File::Mode::kRead);
  const std::int64_t b = file.read_attribute_int("/config", "batch");
  const std::int64_t n = file.read_attribute_int("/config", "points");
  OANET_CHECK(b >= 1 && n >= 1, path, ": /config batch ", b, " and points ", n,
              " must be positive");
  f.loss.obj_geod_th = finite_attribute(file, "/config", "obj_geod_th");
  f.loss.geo_loss_margin = finite_attribute(file, "/config", "geo_loss_margin");
  f.loss.loss_classif = finite_attribute(file, "/config", "loss_classif");
  f.loss.loss_essential = finite_attribute(file, "/config", "loss_essential");
  f.step = f.loss.loss_essential_init_iter;
  f.batch = read_batch(file, f.config, b, n);
  f.eval = read_outputs(file, "eval", f.config.stages(), b, n);
  f.train = read_outputs(file, "train", f.config.stages(), b, n);
  for (const std::string& module : kParityActivationModules)
    f.activations[module] = finite(file, "train/activations_stage0/" + module,
                                   file.read<double>("train/activations_stage0/" + module).data);
  for (int i = 0; i < f.config.stages(); ++i) {
    const std::string s = std::to_string(i);
    StageLosses l;
    l.classif = finite_attribute(file, "train", "classif_" + s);
    l.geo = finite_attribute(file, "train", "geo_" + s);
    l.l2 = finite_attribute(file, "train", "l2_" + s);
    l.precision = finite_attribute(file, "train", "precision_" + s);
    l.recall = finite_attribute(file, "train", "recall_" + s);
    l.loss = finite_attribute(file, "train", "loss_" + s);
    f.losses.push_back(l);
  }
  f.loss_total = finite_attribute(file, "train", "loss_total");
  const ModelTables tables = build_model_tables(f.config);
  f.gradients = read_arena(file, "train/grads", tables.parameters);
  f.running_after = read_arena(file, "train/running_after", tables.buffers);
  const std::string errors = "float32_error_of_reference_code";
  for (const std::string& name : file.attribute_names(errors)) {
    // The tolerance is 3x this: an Inf made every group pass, a negative one every group fail.
    const double error = finite_attribute(file, errors, name);
    OANET_CHECK(error >= 0, path, ": attribute '", name, "' of '", errors, "' is ", error,
                ", a relative error cannot be negative (the fixture is corrupt)");
    f.published_float32_error[name] = error;
  }
  return f;
}

}  // namespace

ParityFixture ParityFixture::load(const std::string& path) {
  return read_hdf5_file(path, [&] { return read_fixture(path); });
}

bool gradient_is_structurally_zero(const std::string& name) {
  const auto ends_with = [&](const std::string& suffix) {
    return name.size() >= suffix.size() &&
           name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  // PointCN's conv.3 feeds the InstanceNorm of conv.4; down1's conv.3 feeds the softmax over
  // the points. Both remove any per-channel constant. (up1's softmax runs over the clusters.)
  const bool pointcn = name.find(".l1_1.") != std::string::npos ||
                       name.find(".l1_2.") != std::string::npos;
  const bool pool = name.find(".down1.") != std::string::npos;
  return (pointcn || pool) && ends_with(".conv.3.bias");
}

std::vector<ParityGroup> compare_parity(const ParityFixture& fixture, const ParityRun& run,
                                        ParityPrecision precision) {
  std::vector<ParityGroup> groups;
  const auto add = [&](const std::string& name, double error, bool compared = true) {
    ParityGroup g;
    g.name = name;
    g.error = error;
    const auto it = fixture.published_float32_error.find(name);
    g.published_float32_error = it == fixture.published_float32_error.end() ? NAN : it->second;
    const double float_rule =
        std::max(kParityFloatFactor * g.published_float32_error, kParityFloatFloor);
    g.tolerance = precision == ParityPrecision::kDouble ? kParityDoubleTolerance
                  : precision == ParityPrecision::kHalf ? kParityHalfScale * float_rule
                                                        : float_rule;
    g.compared = compared;
    // A group the fixture has no published error for cannot be judged in float: it fails.
    g.passed = !compared || (error <= g.tolerance);
    groups.push_back(g);
  };
  const auto logits = [](const StageOutput& a, const StageOutput& b) {
    return relative_error(a.logits, b.logits);
  };
  const auto e_hat = [](const StageOutput& a, const StageOutput& b) {
    return e_hat_error(a.e_hat, b.e_hat);
  };
  add("eval/logits", stage_max(run.eval.stages, fixture.eval, logits));
  add("eval/e_hat", stage_max(run.eval.stages, fixture.eval, e_hat));
  add("train/logits", stage_max(run.train.stages, fixture.train, logits));
  add("train/e_hat", stage_max(run.train.stages, fixture.train, e_hat));

  double activations = 0;
  if (run.activations) {
    for (const std::string& module : kParityActivationModules) {
      const auto it = run.activations->find(module);
      activations = std::max(activations, it == run.activations->end()
                                              ? INFINITY
                                              : relative_error(it->second,
                                                               fixture.activations.at(module)));
    }
  }
  add("train/activations_stage0", activations, run.activations.has_value());
  add("train/losses", losses_error(fixture, run.step));

  const ModelTables tables = build_model_tables(fixture.config);
  const double zero_floor = 1e-3 * max_abs(fixture.gradients);
  for (int stage = 0; stage < fixture.config.stages(); ++stage) {
    std::vector<double> errors;
    for (const TensorSpec& spec : tables.parameters.specs()) {
      if (spec.stage != stage) continue;
      errors.push_back(run.gradients.size() != fixture.gradients.size()
                           ? INFINITY
                           : relative_error(run.gradients.data() + spec.offset,
                                            fixture.gradients.data() + spec.offset, spec.size,
                                            gradient_is_structurally_zero(spec.name) ? zero_floor
                                                                                     : 0.0));
    }
    const std::string name = "train/grads/" + fixture.config.stage_prefix(stage);
    add(name, *std::max_element(errors.begin(), errors.end()));
    add(name + ":median", median(errors));
  }
  add("train/running_after", relative_error(run.running_after, fixture.running_after));
  return groups;
}

bool all_passed(const std::vector<ParityGroup>& groups) {
  return std::all_of(groups.begin(), groups.end(), [](const ParityGroup& g) { return g.passed; });
}

ParityRun run_backend_parity(ModelBackend& backend, const ParityFixture& fixture) {
  ParityRun run;
  backend.set_state(fixture.state);
  backend.set_adam_state(AdamState{});
  run.eval = backend.forward(fixture.batch, false);
  backend.set_state(fixture.state);
  run.train = backend.forward(fixture.batch, true);
  backend.set_state(fixture.state);  // the step's own forward starts from the fixture's buffers
  AdamConfig frozen;
  frozen.lr = 0;
  run.step = backend.train_step(fixture.batch, fixture.step, fixture.loss, frozen);
  const std::vector<float> gradients = backend.gradients();
  run.gradients.assign(gradients.begin(), gradients.end());
  const ModelState<float> after = backend.state();
  run.running_after.assign(after.buffers.begin(), after.buffers.end());
  return run;
}

}  // namespace oanet::reference
