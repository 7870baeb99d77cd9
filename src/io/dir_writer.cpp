#include <ntrailer/io/dir_writer.hpp>

#include <ntrailer/io/input.hpp>

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace ntrailer {
namespace fs = std::filesystem;

namespace {

// Paths longer than this are shortened in messages (PATH_MAX is 4096).
constexpr std::size_t kMaxQuotedPath = 240;
constexpr const char* kStageTag = ".ntrailer-stage-";

std::string shown(const std::string& p) {
  return shorten(p, kMaxQuotedPath);
}

std::string error_text(int err) {
  return std::strerror(err);
}

// Distinguishes the staging folders and temporary files of two writers in one process.
std::atomic<unsigned long> g_serial{0};

std::string unique_suffix() {
  return std::to_string(::getpid()) + "-" + std::to_string(g_serial.fetch_add(1));
}

// What an entry that is not a regular file is, for the refusal to replace it.
const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISLNK(m)) return "a symbolic link";
  return "not a regular file";
}

// flock(2) on the directory `path` itself, retried until the locked directory is the one the
// path names (a writer that committed meanwhile exchanged it for a new one). Returns the
// descriptor holding the lock.
int lock_directory(const std::string& path) {
  for (;;) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return -errno;
    while (::flock(fd, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return -err;
    }
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino)
      return fd;
    ::close(fd);  // the directory was replaced, or removed, while we waited: try again
    if (::access(path.c_str(), F_OK) != 0) return -ENOENT;
  }
}

void sync_path(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Syncs every regular file below `p` (what the staging folder received) and the folders.
void sync_tree(const fs::path& p) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (fs::is_directory(st)) {
    for (const fs::directory_entry& e : fs::directory_iterator(p, ec)) sync_tree(e.path());
    sync_path(p.string());
  } else if (fs::is_regular_file(st)) {
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      ::fsync(fd);
      ::close(fd);
    }
  }
}

void copy_file_contents(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (!fs::copy_file(from, to, fs::copy_options::none, ec))
    throw OutputError(shown(to.string()) + ": cannot be written: " + ec.message());
}

// Carries `from` (an entry of the directory being replaced) over into `to` (in the staging
// folder): folders re-made, regular files hard-linked (copied where links are refused),
// symbolic links re-made; anything else is refused rather than dropped.
void carry_over(const fs::path& from, const fs::path& to) {
  struct stat st {};
  if (::lstat(from.c_str(), &st) != 0)
    throw OutputError(shown(from.string()) + ": cannot be read: " + error_text(errno));
  if (S_ISDIR(st.st_mode)) {
    if (::mkdir(to.c_str(), st.st_mode & 07777) != 0)
      throw OutputError(shown(to.string()) + ": cannot be created: " + error_text(errno));
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(from, ec))
      carry_over(e.path(), to / e.path().filename());
    if (ec) throw OutputError(shown(from.string()) + ": cannot be read: " + ec.message());
  } else if (S_ISREG(st.st_mode)) {
    if (::link(from.c_str(), to.c_str()) != 0) {
      if (errno == EXDEV || errno == EPERM || errno == EMLINK)
        copy_file_contents(from, to);
      else
        throw OutputError(shown(to.string()) + ": cannot be written: " + error_text(errno));
    }
  } else if (S_ISLNK(st.st_mode)) {
    std::error_code ec;
    const fs::path target = fs::read_symlink(from, ec);
    if (!ec) fs::create_symlink(target, to, ec);
    if (ec) throw OutputError(shown(to.string()) + ": cannot be written: " + ec.message());
  } else {
    throw OutputError(shown(from.string()) + ": is " + kind_of(st.st_mode) +
                      "; cannot be carried over into the new contents");
  }
}

bool is_folder_entry(const std::string& owned) {
  return !owned.empty() && owned.back() == '/';
}

std::string entry_name(const std::string& owned) {
  return is_folder_entry(owned) ? owned.substr(0, owned.size() - 1) : owned;
}

// The absolute, lexically normal form of `p`, its existing part with symbolic links resolved.
fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) r = fs::absolute(p, ec).lexically_normal();
  return r;
}

// Whether `inner` is `outer` or lies below it (both absolute and normal).
bool is_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i)
    if (i == inner.end() || *i != *o) return false;
  return true;
}

// Removes the entries of `folder` named PREFIX + "PID-N" (what a killed writer staged). Called
// only while holding the lock under which such entries are made, so none of them is in use.
void remove_stale(const std::string& folder, const std::string& prefix) {
  DIR* d = ::opendir(folder.c_str());
  if (!d) return;
  const auto digits = [](const std::string& t) {
    return !t.empty() &&
           std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = n.substr(prefix.size());
    const std::size_t dash = rest.find('-');
    if (dash != std::string::npos && digits(rest.substr(0, dash)) && digits(rest.substr(dash + 1)))
      stale.push_back(n);
  }
  ::closedir(d);
  for (const std::string& n : stale) {
    std::error_code ec;
    fs::remove_all(fs::path(folder) / n, ec);
  }
}

}  // namespace

StagedFile::StagedFile(const std::string& path, std::string shown_as)
    : shown_(std::move(shown_as)) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) throw OutputError(shown(shown_) + ": cannot be created: " + error_text(errno));
}

StagedFile::~StagedFile() {
  if (fd_ >= 0) ::close(fd_);
}

void StagedFile::write(const char* data, std::size_t size) {
  for (std::size_t done = 0; err_ == 0 && done < size;) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      err_ = n < 0 ? errno : EIO;
    else
      done += std::size_t(n);
  }
  if (err_ != 0) throw OutputError(shown(shown_) + ": cannot be written: " + error_text(err_));
}

void StagedFile::close() {
  if (fd_ < 0) return;
  int err = err_;
  if (err == 0 && ::fsync(fd_) != 0) err = errno;
  if (::close(fd_) != 0 && err == 0) err = errno;
  fd_ = -1;
  if (err != 0) throw OutputError(shown(shown_) + ": cannot be written: " + error_text(err));
}

DirectoryWriter::DirectoryWriter(const std::string& dir, DirectoryWriterOptions options)
    : shown_(dir), options_(std::move(options)) {
  std::error_code ec;
  fs::path abs = fs::absolute(dir, ec).lexically_normal();
  if (ec || dir.empty()) throw OutputError(shown(dir) + ": cannot be created: no such directory");
  if (!abs.has_filename()) abs = abs.parent_path();  // "DIR/" names DIR
  if (!abs.has_filename() || abs == abs.root_path())
    throw OutputError(shown(dir) + ": cannot be written: is the root folder");
  // A symbolic link to a folder: the folder it names is what gets replaced.
  if (fs::is_symlink(fs::symlink_status(abs, ec))) {
    const fs::path target = fs::canonical(abs, ec);
    if (ec) throw OutputError(shown(dir) + ": cannot be created: " + ec.message());
    abs = target;
  }
  path_ = abs.string();
  parent_ = abs.parent_path().string();
  name_ = abs.filename().string();
  // The working folder cannot be exchanged for a new one under the running process.
  const fs::path cwd = fs::current_path(ec);
  if (!ec && is_within(resolved(cwd.string()), resolved(path_)))
    throw OutputError(ErrorKind::refused, shown(dir) +
                                              ": is the working folder or holds it; write "
                                              "into a folder below it");
  lock();
  try {
    remove_debris();
    std::vector<std::string> earlier;
    for (const std::string& o : options_.owned) {
      struct stat st {};
      const fs::path p = fs::path(path_) / entry_name(o);
      if (::lstat(p.c_str(), &st) != 0) continue;
      earlier.push_back(o);
      const bool ok = is_folder_entry(o) ? S_ISDIR(st.st_mode) : S_ISREG(st.st_mode);
      // Not ours to replace (a FIFO, a device, a link where a result file belongs): the output
      // cannot be written (exit 1), as with a directory in place of summary.json.
      if (!ok && options_.earlier != EarlierResults::refuse)
        throw OutputError((fs::path(dir) / entry_name(o)).string() + ": is " + kind_of(st.st_mode) +
                          "; cannot be replaced");
    }
    if (!earlier.empty() && options_.earlier == EarlierResults::refuse)
      throw OutputError(ErrorKind::refused, shown(dir) + ": " + options_.earlier_message);
    make_staging();
  } catch (...) {
    if (staging_fd_ >= 0) ::close(staging_fd_);
    if (!staging_.empty()) fs::remove_all(staging_, ec);
    if (created_) ::rmdir(path_.c_str());
    ::close(lock_fd_);
    throw;
  }
}

DirectoryWriter::~DirectoryWriter() {
  std::error_code ec;
  if (staging_fd_ >= 0) ::close(staging_fd_);
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  // Removed only while still locked, so that a writer waiting for it finds it gone and retries.
  if (created_ && !committed_) ::rmdir(path_.c_str());  // fails, harmlessly, unless empty
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void DirectoryWriter::lock() {
  for (int attempt = 0;; ++attempt) {
    std::error_code ec;
    const bool made = fs::create_directories(path_, ec);
    if (ec) throw OutputError(shown(shown_) + ": cannot be created: " + ec.message());
    if (!fs::is_directory(path_, ec))
      throw OutputError(shown(shown_) + ": cannot be created: Not a directory");
    const int fd = lock_directory(path_);
    if (fd >= 0) {
      lock_fd_ = fd;
      created_ = made;
      return;
    }
    // Removed by a writer that made it and failed, between our mkdir and our lock: again.
    if (fd != -ENOENT || attempt > 100)
      throw OutputError(shown(shown_) + ": cannot be locked: " + error_text(-fd));
  }
}

void DirectoryWriter::remove_debris() const {
  remove_stale(parent_, "." + name_ + kStageTag);
}

void DirectoryWriter::make_staging() {
  for (;;) {
    const std::string s =
        (fs::path(parent_) / ("." + name_ + kStageTag + unique_suffix())).string();
    if (::mkdir(s.c_str(), 0777) == 0) {
      staging_ = s;
      break;
    }
    if (errno != EEXIST)
      throw OutputError(shown(shown_) + ": cannot be written: its folder " + shown(parent_) +
                        " refuses the staging folder: " + error_text(errno));
  }
  // Locked before it becomes the directory, so that the lock is never free in between.
  staging_fd_ = lock_directory(staging_);
  if (staging_fd_ < 0)
    throw OutputError(shown(shown_) + ": cannot be locked: " + error_text(-staging_fd_));
}

std::string DirectoryWriter::staging() const {
  return staging_;
}

std::string DirectoryWriter::stage_path(const std::string& relative) {
  const fs::path p = fs::path(staging_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec)
    throw OutputError(shown((fs::path(shown_) / relative).parent_path().string()) +
                      ": cannot be created: " + ec.message());
  return p.string();
}

void DirectoryWriter::write(const std::string& relative, const std::string& text) {
  StagedFile f(stage_path(relative), (fs::path(shown_) / relative).string());
  f.write(text.data(), text.size());
  f.close();
}

void DirectoryWriter::discard() {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(staging_, ec))
    fs::remove_all(e.path(), ec);
}

void DirectoryWriter::commit() {
  const fs::path dir(path_), stage(staging_);
  std::set<std::string> dropped;
  if (!committed_ && options_.earlier == EarlierResults::replace)
    for (const std::string& o : options_.owned) dropped.insert(entry_name(o));
  std::set<std::string> staged;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(stage, ec))
    staged.insert(e.path().filename().string());
  if (ec) throw OutputError(shown(shown_) + ": cannot be written: " + ec.message());
  sync_tree(stage);
  // The directory's other entries, carried over; an entry the new contents replace must be of
  // the same kind, and a file only ever replaces a regular file.
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (dropped.count(n)) continue;
    if (staged.count(n)) {
      struct stat old {
      }, now{};
      if (::lstat(e.path().c_str(), &old) == 0 && ::lstat((stage / n).c_str(), &now) == 0) {
        const bool same = S_ISDIR(now.st_mode) ? S_ISDIR(old.st_mode) : S_ISREG(old.st_mode);
        if (!same)
          throw OutputError((fs::path(shown_) / n).string() + ": is " + kind_of(old.st_mode) +
                            "; cannot be replaced");
      }
      continue;
    }
    carry_over(e.path(), stage / n);
  }
  if (ec) throw OutputError(shown(shown_) + ": cannot be read: " + ec.message());
  sync_path(staging_);
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, path_.c_str(), RENAME_EXCHANGE) != 0) {
    // A filesystem without the exchange: two renames, the old contents moved aside first.
    if (errno != EINVAL && errno != ENOSYS)
      throw OutputError(shown(shown_) + ": cannot be written: " + error_text(errno));
    const std::string aside =
        (fs::path(parent_) / ("." + name_ + kStageTag + unique_suffix())).string();
    if (::rename(path_.c_str(), aside.c_str()) != 0)
      throw OutputError(shown(shown_) + ": cannot be written: " + error_text(errno));
    if (::rename(staging_.c_str(), path_.c_str()) != 0) {
      const int err = errno;
      ::rename(aside.c_str(), path_.c_str());
      throw OutputError(shown(shown_) + ": cannot be written: " + error_text(err));
    }
    staging_ = aside;
  }
  sync_path(parent_);
  committed_ = true;
  // The old contents now lie at the staging name; the lock moves to the new directory.
  fs::remove_all(staging_, ec);
  ::close(lock_fd_);
  lock_fd_ = staging_fd_;
  staging_fd_ = -1;
  staging_.clear();
  make_staging();
}

void refuse_output_over_input(const std::string& output, const std::string& input,
                              const std::string& what) {
  const fs::path o = resolved(output), i = resolved(input);
  if (is_within(o, i) || is_within(i, o))
    throw OutputError(ErrorKind::refused,
                      shown(output) + ": is " + what + " " + shown(input) +
                          " (or holds it, or lies inside it), which this command reads; write "
                          "into another directory");
}

void write_file(const std::string& path, const std::string& text, bool replace,
                const std::string& exists_message) {
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec).lexically_normal();
  if (ec || !target.has_filename())
    throw OutputError(shown(path) + ": cannot be written: not a file name");
  const std::string folder = target.parent_path().string();
  const int lock = lock_directory(folder);
  if (lock < 0) throw OutputError(shown(path) + ": cannot be written: " + error_text(-lock));
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }
  } unlock{lock};
  struct stat st {};
  if (::lstat(target.c_str(), &st) == 0) {
    if (!replace) throw OutputError(ErrorKind::refused, shown(path) + ": " + exists_message);
    if (!S_ISREG(st.st_mode))
      throw OutputError(ErrorKind::refused, shown(path) + ": is " + kind_of(st.st_mode) +
                                                "; only a regular file is replaced");
  }
  remove_stale(folder, "." + target.filename().string() + ".partial-");
  const fs::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".partial-" + unique_suffix());
  try {
    StagedFile f(tmp.string(), path);
    f.write(text.data(), text.size());
    f.close();
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  // Without `replace`, link(2) refuses a file made meanwhile by a writer that took no lock.
  const int rc =
      replace ? std::rename(tmp.c_str(), target.c_str()) : ::link(tmp.c_str(), target.c_str());
  const int err = errno;
  if (rc != 0 || !replace) ::unlink(tmp.c_str());
  if (rc != 0) {
    if (err == EEXIST) throw OutputError(ErrorKind::refused, shown(path) + ": " + exists_message);
    throw OutputError(shown(path) + ": cannot be written: " + error_text(err));
  }
  sync_path(folder);
}

}  // namespace ntrailer
