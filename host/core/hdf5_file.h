// A small RAII wrapper over the HDF5 C API: the fixtures, the OANet data dumps and the checkpoints
// all go through it. Every error names the file and the object.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace oanet {

template <class T>
struct HostArray {
  std::vector<T> data;
  std::vector<std::int64_t> shape;  // empty for a scalar
  std::size_t size() const { return data.size(); }
};

class Hdf5File {
 public:
  // kTruncate builds the file in memory and writes it to |path| in close() (checked): nothing
  // reaches the disk before, and a failed write leaves no HDF5 handle open on a torn file. Either
  // writing mode leaves the file with its checksum (host/core/hdf5_checksum.h), and a file that
  // has one is opened only once it is verified. (The readers of whole files read those without
  // one in a child process first: host/core/hdf5_probe.h.)
  enum class Mode { kRead, kReadWrite, kTruncate };
  Hdf5File(const std::string& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  Hdf5File(Hdf5File&& other) noexcept;
  Hdf5File& operator=(Hdf5File&&) = delete;

  const std::string& path() const { return path_; }
  bool exists(const std::string& object) const;
  // Names of the members of |group| ("/" for the root), sorted as HDF5 stores them.
  std::vector<std::string> list(const std::string& group) const;
  std::vector<std::int64_t> shape(const std::string& dataset) const;

  // Reads |dataset| converting its stored type to T (float, double or int64).
  template <class T>
  HostArray<T> read(const std::string& dataset) const;
  // Reads and checks the shape; the error names both shapes.
  template <class T>
  HostArray<T> read(const std::string& dataset, const std::vector<std::int64_t>& expected) const;
  // Creates intermediate groups; replaces an existing dataset. T: float, double or int64.
  template <class T>
  void write(const std::string& dataset, const T* data, const std::vector<std::int64_t>& shape);

  // Creates |group| and its parents where missing (a place for attributes without datasets).
  void create_group(const std::string& group);

  // Scalar attributes of |object| ("/" for the file). Missing attribute: oanet::Error.
  bool has_attribute(const std::string& object, const std::string& name) const;
  std::vector<std::string> attribute_names(const std::string& object) const;
  double read_attribute_double(const std::string& object, const std::string& name) const;
  std::int64_t read_attribute_int(const std::string& object, const std::string& name) const;
  std::string read_attribute_string(const std::string& object, const std::string& name) const;
  void write_attribute(const std::string& object, const std::string& name, double value);
  void write_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void write_attribute(const std::string& object, const std::string& name,
                       const std::string& value);
  // Flushes everything written so far to the file; throws oanet::Error naming it if HDF5 cannot.
  void flush();
  // Closes the file now, reporting what the destructor cannot: a failed final write (for
  // kTruncate, the whole file's, naming the system's reason). Nothing may be read or written
  // after. A kTruncate file destroyed without close() is discarded: nothing is written.
  void close();

 private:
  std::string path_;
  std::int64_t file_ = -1;  // hid_t
  bool in_memory_ = false;  // kTruncate: written to path_ by close()
  bool in_place_ = false;   // kReadWrite: its checksum recomputed when closed (hdf5_checksum.h)
};

std::string shape_to_string(const std::vector<std::int64_t>& shape);

}  // namespace oanet
