// Crafting hostile HDF5 files in a test, with the HDF5 C API: what a corrupt download, another
// tool or an attacker could hand the readers (array-valued attributes, datasets that declare far
// more than they store, values of the wrong type). Generated in the tests rather than committed
// as binaries. Every helper opens |path| read-write, changes one object and closes it; a failure
// is a test failure (ADD_FAILURE) naming the object.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace oanet::test {

// |name| of |object| becomes a 1-D array attribute of |values| (float64).
void set_array_attribute(const std::string& path, const std::string& object,
                         const std::string& name, const std::vector<double>& values);
// |name| of |object| becomes a 1-D array attribute of fixed-length strings.
void set_string_array_attribute(const std::string& path, const std::string& object,
                                const std::string& name, const std::vector<std::string>& values);
// |name| of |object| becomes a scalar attribute of the given stored type.
void set_double_attribute(const std::string& path, const std::string& object,
                          const std::string& name, double value);
void set_int_attribute(const std::string& path, const std::string& object,
                       const std::string& name, std::int64_t value);
void set_string_attribute(const std::string& path, const std::string& object,
                          const std::string& name, const std::string& value);

// |dataset| is replaced by a float32 dataset of |dims| whose chunks are never written: the file
// stays small whatever it declares (a 35 KB dump can declare N = 2e9 points).
void set_declared_dataset(const std::string& path, const std::string& dataset,
                          const std::vector<std::uint64_t>& dims);
// |dataset| is replaced by a float32 dataset of |shape| holding |values|.
void set_float_dataset(const std::string& path, const std::string& dataset,
                       const std::vector<std::uint64_t>& shape, const std::vector<float>& values);
// Element |index| of the float32 (or float64) |dataset| becomes |value|, everything else kept.
void set_dataset_element(const std::string& path, const std::string& dataset, std::size_t index,
                         double value);

}  // namespace oanet::test
