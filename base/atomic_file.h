// Replacing a file whole, so that a reader, or a run killed at any moment, finds the old contents
// or the new ones and never a torn file: write a temporary in the same folder (where rename is
// atomic), close it, flush it to disk, rename it over the target, then flush the folder entry.
// Every step is checked: a full disk (ENOSPC), a read-only file system (EROFS), a folder without
// write permission (EACCES) or a path under a file (ENOTDIR) is an oanet::Error naming the target
// and the system's reason, and leaves the target as it was.
//
// An output a user names (Owner::kUser): only regular files are replaced. A link is followed: the
// file it names is replaced, the link kept. A target that exists and is not a regular file is
// never replaced: a character device or a FIFO (/dev/stdout, /dev/full, a pipe) is written in
// place at commit() from a temporary in the temporary folder ($TMPDIR), as `cat FILE > TARGET`
// would; a folder, block device or socket is refused when the AtomicFile is made, before any
// work. A file the program owns (Owner::kProgram: a cache) is always replaced, whatever is there.
#pragma once
#include <string>
#include <string_view>

namespace oanet {

// One replacement of |target|: write the file at temporary() with any library, close it checking
// the close, then commit(). Destroyed uncommitted (an error on the way), it removes the
// temporary and leaves |target| as it was.
// Who writes |target|. kOneProcess: the temporary is "<target>.tmp", and a stale one left by a
// killed run is overwritten. kManyProcesses (a cache that processes running at once share): the
// temporary is "<target>.<pid>-<n>.tmp", so that two writers never write into one file; the last
// rename wins.
enum class Writers { kOneProcess, kManyProcesses };

// Whose path |target| is. kUser: an output named on the command line (see the top). kProgram: a
// file at a path of the program's own (the matmul tuning cache), where a link, FIFO or device is
// damage to repair: the rename replaces it with a regular file (a FIFO written in place would
// block every run, a link to /dev/zero would never be repaired).
enum class Owner { kUser, kProgram };

class AtomicFile {
 public:
  explicit AtomicFile(std::string target, Writers writers = Writers::kOneProcess,
                      Owner owner = Owner::kUser);
  ~AtomicFile() { abandon(); }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& target() const { return target_; }
  // Ends in ".tmp" (see Writers): readers never open it. For a target written in place, a fresh
  // file in the temporary folder.
  const std::string& temporary() const { return temporary_; }

  // fsyncs the closed temporary, renames it over target() and fsyncs the folder. Throws
  // oanet::Error naming the path and the system's reason.
  void commit();
  // Removes the temporary unless it was committed; target() is untouched.
  void abandon() noexcept;

 private:
  std::string target_;
  std::string replaced_;  // the regular file a commit renames over: target_, or where it links
  std::string temporary_;
  bool in_place_ = false;  // target_ is a device or FIFO, written through at commit()
  int slot_ = -1;  // in the table remove_pending_temporaries() clears
  bool committed_ = false;
};

// |contents| as the new file |temporary| (created or truncated), every write and the close
// checked; errors name |target|, the file being made, and the system's reason (no space left on
// device, read-only file system, permission denied, not a directory).
void write_new_file(const std::string& temporary, std::string_view contents,
                    const std::string& target);

// |contents| (text or binary) as the whole of |path|, through an AtomicFile; every write and the
// close are checked.
void write_file_atomically(const std::string& path, std::string_view contents,
                           Writers writers = Writers::kOneProcess, Owner owner = Owner::kUser);

// Removes the temporary of every AtomicFile alive, for a signal handler that ends the process
// at once (async-signal-safe: unlink only). Targets are untouched: each is old or new.
void remove_pending_temporaries() noexcept;

// The fault-injection seam of the durable-write path, for tests where no small file system can
// be mounted: with OANET_FAULT_COMMIT=K in the environment, the K-th commit() of the process
// (counting from 1) fails as a full disk would (ENOSPC) before its rename.
inline constexpr const char* kFaultCommitVariable = "OANET_FAULT_COMMIT";

}  // namespace oanet
