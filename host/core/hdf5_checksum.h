// The checksum of the HDF5 files oanet-vk writes, kept in the file's user block: the first
// kChecksumBlockBytes bytes, which HDF5 reserves for the application and skips when it parses
// (h5py and every HDF5 reader still open the file). It is checked before libhdf5 parses a file, so
// that a changed byte of a checkpoint is a named error rather than a crash inside the library
// (libhdf5 1.10.8 dereferences a corrupt attribute name in H5Aget_name_by_idx). It guards against
// damage, not against a crafted file: anyone can write a valid checksum.
//
// The block holds three text lines, NUL-padded:
//   oanet-vk checksum 1
//   crc32 <8 hex digits>        (zlib's CRC-32 of every byte after the block)
//   bytes <decimal>             (how many bytes follow the block)
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace oanet {

inline constexpr std::size_t kChecksumBlockBytes = 512;  // HDF5's smallest user block

// Writes the checksum of |image| (a whole file whose user block is kChecksumBlockBytes) into its
// user block.
void stamp_checksum(std::vector<char>& image);

// After |path| was changed in place (Hdf5File::Mode::kReadWrite): its checksum, where it has one,
// recomputed and written into its user block. Throws oanet::Error naming the file.
void restamp_checksum(const std::string& path);

// Whether |path| is a regular file whose user block holds a checksum (read, not verified).
bool has_checksum(const std::string& path);

// Reads |path| and compares it with its checksum. Returns false for a file without one (written
// by another tool, or by oanet-vk before 2026-12-24). Throws oanet::Error naming the file when it
// is not a regular file, cannot be read, or differs from its checksum.
bool verify_checksum(const std::string& path);

}  // namespace oanet
