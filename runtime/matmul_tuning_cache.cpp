#include "runtime/matmul_tuning_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "base/atomic_file.h"
#include "runtime/errors.h"

namespace oanet::rt {
namespace {

using Json = nlohmann::json;
// 2: configurations say whether operands are texels; 3: and where the products of float16 maps run
// (the cooperative kernel), with what was timed to decide that; 4: those timings are named
// float16_products.
constexpr int kFormat = 4;
// An entry is about 3 KB: a larger file is not one this project wrote (a link to /dev/zero, a log).
constexpr std::uint64_t kLargestCache = 1 << 20;

// A field of an entry that is out of its range: reported as a malformed entry.
struct BadField : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The count |field| of |j|: a JSON unsigned integer of 32 bits (nlohmann's get<uint32_t> would turn
// -16 into 4294967280).
std::uint32_t count_from(const Json& j, const char* field) {
  const Json& value = j.at(field);
  if (!value.is_number_unsigned() || value.get<std::uint64_t>() > 0xffffffffu)
    throw BadField(detail::concat("'", field, "' is ", value.dump(), ", not a 32-bit count"));
  return value.get<std::uint32_t>();
}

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
  return {count_from(j, "wg_x"),
          count_from(j, "wg_y"),
          count_from(j, "tm"),
          count_from(j, "tn"),
          count_from(j, "bk"),
          j.at("texels").get<bool>(),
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

// Timings of |shapes| shapes each: finite, non-negative rates.
std::vector<MatmulCandidateTiming> timings_from(const Json& j, std::size_t shapes) {
  std::vector<MatmulCandidateTiming> timings;
  for (const Json& c : j) {
    timings.push_back({config_from(c.at("config")), c.at("gflops").get<std::vector<double>>()});
    if (timings.back().gflops.size() > shapes)
      throw BadField(detail::concat("a candidate has ", timings.back().gflops.size(), " rates for ",
                                    shapes, " shapes"));
    for (double g : timings.back().gflops)
      if (!std::isfinite(g) || g < 0.0)
        throw BadField(detail::concat("a candidate's rate is ", g, " GFLOP/s"));
  }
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
  return {count_from(j, "vendor_id"), count_from(j, "device_id"), count_from(j, "driver_version"),
          j.at("driver_name").get<std::string>(), j.at("kernel_version").get<std::string>()};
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
  op.m = count_from(j, "m");
  op.n = count_from(j, "n");
  op.k = count_from(j, "k");
  op.batch = count_from(j, "batch");
  if (op.m == 0 || op.n == 0 || op.k == 0 || op.batch == 0)
    throw BadField(detail::concat("a shape has an empty side (", j.dump(), ")"));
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
          {"float16_products", to_json(t.float16_products)},
          {"choice", {{"overall", to_json(t.overall)}, {"per_class", per_class}}}};
}

MatmulTuning tuning_from(const Json& j) {
  MatmulTuning t;
  t.key = key_from(j.at("key"));
  for (const Json& s : j.at("shapes")) t.shapes.push_back(shape_from(s));
  t.candidates = timings_from(j.at("candidates"), t.shapes.size());
  t.float16_products = timings_from(j.at("float16_products"), t.shapes.size());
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
  } catch (const std::exception&) {  // Json::exception or BadField
    return std::nullopt;
  }
}

void warn(const std::string& path, const std::string& reason) {
  std::fprintf(stderr, "oanet: ignoring the matmul tuning cache %s: %s\n", path.c_str(),
               reason.c_str());
}

// The text of the file at |path|, or why it is not read: a file that is not regular (a FIFO would
// block, a link to /dev/zero never end) or larger than kLargestCache is refused unread.
std::optional<std::string> read_cache_text(const std::string& path, std::string& why) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    why = detail::concat("cannot be read (", std::strerror(errno), ")");
    return std::nullopt;
  }
  struct stat info {};
  std::string text;
  if (fstat(fd, &info) != 0) {
    why = detail::concat("cannot be read (", std::strerror(errno), ")");
  } else if (!S_ISREG(info.st_mode)) {
    why = "not a regular file (a device, FIFO or folder); `oanet tune` replaces it";
  } else if (static_cast<std::uint64_t>(info.st_size) > kLargestCache) {
    why = detail::concat("its ", info.st_size, " bytes are more than a cache holds (",
                         kLargestCache, "); `oanet tune` replaces it");
  } else {
    // Read to the end (the file may grow between fstat and read), never past the limit.
    char buffer[65536];
    for (;;) {
      const ssize_t n = read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) why = detail::concat("cannot be read (", std::strerror(errno), ")");
      if (n <= 0) break;
      text.append(buffer, static_cast<std::size_t>(n));
      if (text.size() > kLargestCache) {
        why = detail::concat("more than a cache holds (", kLargestCache, " bytes)");
        break;
      }
    }
  }
  close(fd);
  if (!why.empty()) return std::nullopt;
  return text;
}

// The file's JSON, or null (missing: silently; unreadable or not ours: with a warning when |loud|).
Json read_cache_file(const std::string& path, bool loud) {
  std::error_code error;
  if (!std::filesystem::exists(path, error) && !std::filesystem::is_symlink(path, error))
    return nullptr;
  std::string why;
  const std::optional<std::string> text = read_cache_text(path, why);
  if (!text) {
    if (loud) warn(path, why);
    return nullptr;
  }
  Json j = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    if (loud) warn(path, "not valid JSON");
    return nullptr;
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat || !j.contains("devices") ||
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
    } catch (const std::exception& e) {  // Json::exception or BadField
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
  // The path is the program's: a FIFO or link there is replaced (`oanet tune` repairs it).
  write_file_atomically(path, Json{{"format", kFormat}, {"devices", devices}}.dump(2) + "\n",
                        Writers::kManyProcesses, Owner::kProgram);
}

}  // namespace oanet::rt
