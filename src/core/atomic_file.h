// Atomic output: data goes to "PATH.tmp-XXXXXX" in the destination's directory, is flushed
// to disk and renamed over PATH only when complete. If writing throws, the temporary is
// removed and a file already at PATH is left untouched, so a crash never leaves a
// half-written file that looks whole.
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace orosim::core {

// Text and binary variants (identical bytes on POSIX; the binary one never translates).
// Throws IoError when the temporary cannot be created, written, synced or renamed; any
// exception from `writer` propagates after the temporary is removed.
void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& writer);
void writeFileAtomicBinary(const std::string& path, const std::function<void(std::ostream&)>& writer);
// Convenience: the whole content at once.
void writeFileAtomic(const std::string& path, const std::string& bytes);

// Low-level form for writers that need a file name (e.g. zlib's gzopen): create, write
// tempPath() by any means, then commit(). Destruction without commit() removes the temporary.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& tempPath() const { return temp_; }
  // fsync the temporary, rename it to path(), fsync the directory. Throws IoError.
  void commit();
  // Removes the temporary now (also done by the destructor).
  void discard();

 private:
  std::string path_;
  std::string temp_;
  bool done_ = false;
};

// A whole output directory, written as DIR.partial and renamed over DIR by commit(). An
// existing DIR is replaced only when it holds `marker` (a file an earlier run of the same
// command wrote), so a mistyped --out never deletes someone's data: InputError naming
// `command` otherwise. Without commit() the partial directory is removed.
class StagedDirectory {
 public:
  StagedDirectory(const std::string& dir, const std::string& marker, const std::string& command);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  const std::string& path() const { return temp_; }  // write here
  std::string file(const std::string& relative) const;  // path() / relative
  void commit();

 private:
  std::string dir_, temp_;
  bool done_ = false;
};

}  // namespace orosim::core
