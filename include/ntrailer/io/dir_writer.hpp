// One way to write a directory: every command that writes one (simulate, sweep, merge, compare,
// plot, new) goes through DirectoryWriter or write_file().
//
// The directory is locked (flock(2) on the directory itself, so no lock file is left in it) for
// the writer's whole life. New contents are written into a private staging folder beside it
// (`.NAME.ntrailer-stage-PID-N` in the parent), and commit() makes them the directory's in one
// step: entries of the directory that are kept are hard-linked into the staging folder, which is
// then exchanged with the directory (renameat2(RENAME_EXCHANGE)), and the old contents removed.
// A reader, a second writer, a full disk or a killed process therefore only ever see the old
// contents or the complete new ones; a killed writer leaves at most a hidden staging folder in
// the parent, which the next writer of the same directory removes.
#pragma once

#include <ntrailer/io/output.hpp>

#include <string>
#include <vector>

namespace ntrailer {

/// What a writer does with the entries of an earlier result in its directory.
enum class EarlierResults {
  refuse,   ///< any owned entry there: OutputError(refused), nothing touched
  replace,  ///< owned entries dropped at the first commit (--force), others kept
  keep,     ///< everything kept; staged entries of the same name replace them (plot, --resume)
};

struct DirectoryWriterOptions {
  /// The top-level entries the command writes: "name" a regular file, "name/" a folder. One of
  /// them present marks an earlier result. Entries the command does not own are always kept.
  std::vector<std::string> owned;
  EarlierResults earlier = EarlierResults::refuse;
  /// The refusal's text after "DIR: " (for example "holds the files of an earlier run; pass
  /// --force to replace them").
  std::string earlier_message = "holds earlier results; pass --force to replace them";
};

/// A staged file: created exclusively, written in order, synced and closed by close(); a write
/// error (ENOSPC, EFBIG under a file-size limit, EIO) is an OutputError naming `shown`.
class StagedFile {
 public:
  StagedFile(const std::string& path, std::string shown);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  void write(const char* data, std::size_t size);
  void close();

 private:
  int fd_{-1};
  int err_{0};
  std::string shown_;
};

class DirectoryWriter {
 public:
  /// Creates `dir` (and its parents) if missing, locks it, removes what a killed writer of it
  /// left in its parent, and applies options.earlier. Blocks while another writer holds it.
  DirectoryWriter(const std::string& dir, DirectoryWriterOptions options);
  /// Without a commit: the staging folder removed, and `dir` too if this writer made it and it
  /// is still empty.
  ~DirectoryWriter();
  DirectoryWriter(const DirectoryWriter&) = delete;
  DirectoryWriter& operator=(const DirectoryWriter&) = delete;

  /// The directory as given.
  const std::string& dir() const noexcept { return shown_; }
  /// The folder the next commit publishes (empty after each commit); writers outside the library
  /// (the plotting process) write into it directly.
  std::string staging() const;
  /// staging()/relative, its folders created.
  std::string stage_path(const std::string& relative);
  /// Stages `text` as `relative` (folders created).
  void write(const std::string& relative, const std::string& text);
  /// Makes the staged entries, with the kept entries of the directory, its contents at once.
  /// May be called again (a sweep's checkpoints): each commit starts from the last one.
  void commit();
  /// Forgets what is staged since the last commit.
  void discard();

 private:
  void lock();
  void make_staging();
  void remove_debris() const;

  std::string shown_;
  std::string path_;     // absolute, lexically normal
  std::string parent_;   // its folder
  std::string name_;     // its last component
  std::string staging_;  // current staging folder
  DirectoryWriterOptions options_;
  int lock_fd_{-1};
  int staging_fd_{-1};
  bool created_{false};
  bool committed_{false};
};

/// Refuses (OutputError, ErrorKind::refused, before anything is written) an output directory
/// that is one of a command's inputs, lies inside one, or holds one: `merge -o S0 S0 S1`.
void refuse_output_over_input(const std::string& output, const std::string& input,
                              const std::string& what);

/// Writes one file (`ntrailer new`, a sweep's Python outputs): under a lock on its folder,
/// through a synced temporary file and a rename. An existing file is refused unless `replace`;
/// anything but a regular file (a directory, a FIFO, a device, a symlink) is never replaced.
void write_file(const std::string& path, const std::string& text, bool replace,
                const std::string& exists_message = "exists; --force overwrites it");

}  // namespace ntrailer
