#include "runtime/matmul_tuning_cache.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/atomic_file.h"
#include "runtime/errors.h"

namespace oanet::rt {
namespace {

using Json = nlohmann::json;
// 2: configurations say whether operands are texels; 3: and where half mode's forward products run
// (the cooperative kernel), with what was timed to decide that.
constexpr int kFormat = 3;

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

Json to_json(const MatmulConfig& c) {
  return {{"wg_x", c.wg_x},
          {"wg_y", c.wg_y},
          {"tm", c.tm},
          {"tn", c.tn},
          {"bk", c.bk},
          {"texels", c.texels},
          {"cooperative", cooperative_name(c.cooperative)}};
}

// The Cooperative kind named |name|; an unknown name throws as malformed JSON does.
Cooperative cooperative_from(const Json& name) {
  const Json kinds = {{cooperative_name(Cooperative::kNone), Cooperative::kNone},
                      {cooperative_name(Cooperative::kNvidia), Cooperative::kNvidia},
                      {cooperative_name(Cooperative::kEmulated), Cooperative::kEmulated}};
  return kinds.at(name.get<std::string>()).get<Cooperative>();
}

MatmulConfig config_from(const Json& j) {
  return {j.at("wg_x").get<std::uint32_t>(),    j.at("wg_y").get<std::uint32_t>(),
          j.at("tm").get<std::uint32_t>(),      j.at("tn").get<std::uint32_t>(),
          j.at("bk").get<std::uint32_t>(),      j.at("texels").get<bool>(),
          cooperative_from(j.at("cooperative"))};
}

Json to_json(const std::vector<MatmulCandidateTiming>& timings) {
  Json out = Json::array();
  for (const MatmulCandidateTiming& c : timings)
    out.push_back({{"config", to_json(c.config)},
                   {"description", c.config.describe()},
                   {"gflops", c.gflops}});
  return out;
}

std::vector<MatmulCandidateTiming> timings_from(const Json& j) {
  std::vector<MatmulCandidateTiming> timings;
  for (const Json& c : j)
    timings.push_back({config_from(c.at("config")), c.at("gflops").get<std::vector<double>>()});
  return timings;
}

Json to_json(const MatmulTuningKey& k) {
  return {{"vendor_id", k.vendor_id},
          {"device_id", k.device_id},
          {"driver_version", k.driver_version},
          {"driver_name", k.driver_name},
          {"kernel_version", k.kernel_version}};
}

MatmulTuningKey key_from(const Json& j) {
  return {j.at("vendor_id").get<std::uint32_t>(), j.at("device_id").get<std::uint32_t>(),
          j.at("driver_version").get<std::uint32_t>(), j.at("driver_name").get<std::string>(),
          j.at("kernel_version").get<std::string>()};
}

Json to_json(const MatmulOp& op) {
  return {{"m", op.m},
          {"n", op.n},
          {"k", op.k},
          {"batch", op.batch},
          {"transpose_a", op.transpose_a},
          {"transpose_b", op.transpose_b}};
}

MatmulOp shape_from(const Json& j) {
  MatmulOp op;
  op.m = j.at("m").get<std::uint32_t>();
  op.n = j.at("n").get<std::uint32_t>();
  op.k = j.at("k").get<std::uint32_t>();
  op.batch = j.at("batch").get<std::uint32_t>();
  op.transpose_a = j.at("transpose_a").get<bool>();
  op.transpose_b = j.at("transpose_b").get<bool>();
  return op;
}

Json to_json(const MatmulTuning& t, const DeviceInfo& device) {
  Json shapes = Json::array(), per_class = Json::object();
  for (const MatmulOp& op : t.shapes) shapes.push_back(to_json(op));
  for (std::size_t cls = 0; cls < t.per_class.size(); ++cls)
    if (t.per_class[cls]) per_class[transpose_class_name(cls)] = to_json(*t.per_class[cls]);
  return {{"device_name", device.name},
          {"key", to_json(t.key)},
          {"shapes", shapes},
          {"candidates", to_json(t.candidates)},
          {"half_forward", to_json(t.half_forward)},
          {"choice", {{"overall", to_json(t.overall)}, {"per_class", per_class}}}};
}

MatmulTuning tuning_from(const Json& j) {
  MatmulTuning t;
  t.key = key_from(j.at("key"));
  for (const Json& s : j.at("shapes")) t.shapes.push_back(shape_from(s));
  t.candidates = timings_from(j.at("candidates"));
  t.half_forward = timings_from(j.at("half_forward"));
  const Json& choice = j.at("choice");
  t.overall = config_from(choice.at("overall"));
  for (std::size_t cls = 0; cls < t.per_class.size(); ++cls)
    if (choice.at("per_class").contains(transpose_class_name(cls)))
      t.per_class[cls] = config_from(choice.at("per_class").at(transpose_class_name(cls)));
  t.from_cache = true;
  return t;
}

// The same device and driver, whatever the versions: such an entry is this device's to replace.
bool same_device(const MatmulTuningKey& a, const MatmulTuningKey& b) {
  return a.vendor_id == b.vendor_id && a.device_id == b.device_id && a.driver_name == b.driver_name;
}

// The key of a cache entry, or none where it is malformed.
std::optional<MatmulTuningKey> entry_key(const Json& entry) {
  try {
    return key_from(entry.at("key"));
  } catch (const Json::exception&) {
    return std::nullopt;
  }
}

void warn(const std::string& path, const std::string& reason) {
  std::fprintf(stderr, "oanet: ignoring the matmul tuning cache %s: %s\n", path.c_str(),
               reason.c_str());
}

// The file's JSON, or null (missing: silently; unreadable or not ours: with a warning when |loud|).
Json read_cache_file(const std::string& path, bool loud) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return nullptr;
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  if (in.is_open()) text << in.rdbuf();
  if (!in.is_open() || in.bad()) {
    if (loud) warn(path, std::string("cannot be read (") + std::strerror(errno) + ")");
    return nullptr;
  }
  Json j = Json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    if (loud) warn(path, "not valid JSON");
    return nullptr;
  }
  if (!j.is_object() || j.value("format", 0) != kFormat || !j.contains("devices") ||
      !j["devices"].is_array()) {
    if (loud) warn(path, detail::concat("not a format-", kFormat, " matmul tuning cache"));
    return nullptr;
  }
  return j;
}

// Why |t| cannot be trusted on |device|, or empty.
std::string distrust(const MatmulTuning& t, const DeviceInfo& device) {
  const MatmulTuningKey key = matmul_tuning_key(device);
  if (!(t.key == key))
    return detail::concat("its entry for ", device.name, " was tuned with driver version ",
                          t.key.driver_version, " and kernels ", t.key.kernel_version,
                          "; this is driver version ", key.driver_version, " with kernels ",
                          key.kernel_version);
  try {
    check_matmul_config(t.overall, device);
    for (const auto& c : t.per_class)
      if (c) check_matmul_config(*c, device);
  } catch (const oanet::Error& e) {
    return e.what();
  }
  return {};
}

}  // namespace

std::string matmul_tuning_cache_path() {
  std::string folder = env("OANET_CACHE_DIR");
  if (folder.empty() && !env("XDG_CACHE_HOME").empty())
    folder = env("XDG_CACHE_HOME") + "/oanet-vk";
  if (folder.empty() && !env("HOME").empty()) folder = env("HOME") + "/.cache/oanet-vk";
  return folder.empty() ? "" : folder + "/matmul_tuning.json";
}

std::optional<MatmulTuning> read_matmul_tuning(const std::string& path, const DeviceInfo& device) {
  const Json file = read_cache_file(path, /*loud=*/true);
  if (file.is_null()) return std::nullopt;
  const MatmulTuningKey key = matmul_tuning_key(device);
  for (const Json& entry : file["devices"]) {
    const std::optional<MatmulTuningKey> entry_of = entry_key(entry);
    if (!entry_of) warn(path, "skipping an entry without a valid key");
    if (!entry_of || !same_device(*entry_of, key)) continue;
    try {
      MatmulTuning tuning = tuning_from(entry);
      const std::string reason = distrust(tuning, device);
      if (reason.empty()) return tuning;
      warn(path, reason);
    } catch (const Json::exception& e) {
      warn(path, std::string("malformed entry (") + e.what() + ")");
    }
    return std::nullopt;
  }
  return std::nullopt;
}

void write_matmul_tuning(const std::string& path, const DeviceInfo& device,
                         const MatmulTuning& tuning) {
  std::error_code error;
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty() && !std::filesystem::create_directories(folder, error) && error)
    throw oanet::Error(detail::concat("cannot create the matmul tuning cache folder ",
                                      folder.string(), ": ", error.message()));
  // Other devices' entries survive; this device's, and anything unreadable, is replaced.
  Json devices = Json::array();
  const Json old = read_cache_file(path, /*loud=*/false);
  if (!old.is_null())
    for (const Json& entry : old["devices"]) {
      const std::optional<MatmulTuningKey> entry_of = entry_key(entry);
      if (entry_of && !same_device(*entry_of, tuning.key)) devices.push_back(entry);
    }
  devices.push_back(to_json(tuning, device));
  // Processes running at once (tests, tuning jobs) share the cache: each writes its own temporary.
  write_file_atomically(path, Json{{"format", kFormat}, {"devices", devices}}.dump(2) + "\n",
                        Writers::kManyProcesses);
}

}  // namespace oanet::rt
