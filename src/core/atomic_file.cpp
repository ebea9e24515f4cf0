#include "src/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "src/core/error.h"

namespace orosim::core {

namespace {

std::string errnoText() { return std::strerror(errno); }

std::string directoryOf(const std::string& path) {
  const std::size_t p = path.find_last_of('/');
  if (p == std::string::npos) return ".";
  if (p == 0) return "/";
  return path.substr(0, p);
}

std::string randomSuffix() {
  static std::atomic<unsigned long> counter{0};
  static const char* digits = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device rd;
  std::mt19937_64 gen((static_cast<unsigned long long>(rd()) << 32) ^ rd() ^
                      static_cast<unsigned long long>(::getpid()) ^ (counter.fetch_add(1) * 0x9E3779B97F4A7C15ull) ^
                      static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::string s(6, 'x');
  for (char& c : s) c = digits[gen() % 36];
  return s;
}

void syncPath(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) {
    if (directory) return;  // some file systems do not allow opening directories; not fatal
    throw IoError(path + ": cannot reopen for fsync: " + errnoText());
  }
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && !directory) throw IoError(path + ": fsync failed: " + std::strerror(err));
}

void writeWith(const std::string& path, const std::function<void(std::ostream&)>& writer, std::ios::openmode mode) {
  AtomicFile file(path);
  {
    std::ofstream out(file.tempPath(), mode | std::ios::out | std::ios::trunc);
    if (!out) throw IoError(file.tempPath() + ": cannot open temporary file for writing");
    writer(out);
    out.flush();
    if (!out) throw IoError(path + ": write failed (disk full or I/O error)");
    out.close();
    if (out.fail()) throw IoError(path + ": closing the temporary file failed");
  }
  file.commit();
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  if (path.empty()) throw IoError("cannot write a file with an empty name");
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string cand = path + ".tmp-" + randomSuffix();
    const int fd = ::open(cand.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      temp_ = cand;
      return;
    }
    if (errno != EEXIST) throw IoError(path + ": cannot create temporary file " + cand + ": " + errnoText());
  }
  throw IoError(path + ": cannot find a free temporary file name");
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
  if (!done_ && !temp_.empty()) ::unlink(temp_.c_str());
  done_ = true;
}

void AtomicFile::commit() {
  if (done_) throw IoError(path_ + ": atomic file already committed or discarded");
  syncPath(temp_, false);
  // Keep the mode of a file being replaced (the temporary was created 0666 & ~umask).
  struct stat st;
  if (::stat(path_.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::chmod(temp_.c_str(), st.st_mode & 07777);
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    const std::string msg = errnoText();
    discard();
    throw IoError(path_ + ": cannot rename temporary file into place: " + msg);
  }
  done_ = true;
  syncPath(directoryOf(path_), true);
}

void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& writer) {
  writeWith(path, writer, std::ios::openmode{});
}

void writeFileAtomicBinary(const std::string& path, const std::function<void(std::ostream&)>& writer) {
  writeWith(path, writer, std::ios::binary);
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
  writeFileAtomicBinary(path, [&](std::ostream& os) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

StagedDirectory::StagedDirectory(const std::string& dir, const std::string& marker, const std::string& command)
    : dir_(dir), temp_(dir + ".partial") {
  namespace fs = std::filesystem;
  if (fs::exists(dir) && !(fs::is_directory(dir) && (fs::is_empty(dir) || fs::exists(fs::path(dir) / marker))))
    throw InputError(command + ": --out " + dir + " exists and is not an earlier " + command + " output (no " + marker +
                     "); refusing to replace it");
  fs::remove_all(temp_);
  fs::create_directories(temp_);
}

StagedDirectory::~StagedDirectory() {
  if (done_) return;
  std::error_code ec;
  std::filesystem::remove_all(temp_, ec);
}

std::string StagedDirectory::file(const std::string& relative) const { return (std::filesystem::path(temp_) / relative).string(); }

void StagedDirectory::commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::remove_all(dir_, ec);
  if (ec) throw IoError(dir_ + ": cannot remove the earlier output (" + ec.message() + ")");
  fs::rename(temp_, dir_, ec);
  if (ec) throw IoError(temp_ + ": cannot rename to " + dir_ + " (" + ec.message() + ")");
  done_ = true;
}

}  // namespace orosim::core
