// DIR/.sweep.lock, flock()ed by the process that owns DIR. The descriptor is deliberately inherited
// by the runs: if the sweep is SIGKILLed, the lock stays held until its last orphaned run ends, so a
// restart can wait for them (and never computes a point twice). A forked run (the fork runner,
// child_process.h) shares it the same way; it leaves by _exit, so it never runs ~FolderLock, and no
// call here unlocks (flock(LOCK_UN) would release the sweep's lock too: one open file description).
//
// A local sweep, --plan and --merge hold it exclusively (the only writers of summary.csv and
// unfinished.txt); shards hold it shared (they write disjoint points).
//
// Every holder, shared or exclusive, is recorded: DIR/.sweep.holders/HOST-PIDNS-PID-START, one file
// a process, holding its role ("shard 0/2", "merge", ...), host name, PID namespace, pid, start time
// (clock ticks after boot) and the wall-clock time it took the lock. The record is removed when the
// holder releases the lock (also on SIGINT/SIGTERM: it is a registered temporary, io/temporary.h).
// When the lock is busy, the records say who holds it: a record of this host (and PID namespace) is
// alive or provably dead (its pid gone or reused); one of another host cannot be checked from here
// and is taken as alive. So every host sees the same holders and decides the same way (the sweep
// command refuses while one may be alive, and waits only for runs whose recorded holders are all
// provably dead: those of a killed sweep). Across the hosts of a cluster the lock itself excludes
// only where the shared filesystem's flock reaches every host (Linux NFS maps flock to the server's
// byte-range locks); where it does not, the scale-out engine does not rely on it: its merge runs
// after every shard has ended (sweep_engine.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "refshape/io/temporary.h"

namespace refshape::experiments {

class FolderLock {
 public:
  // Opens (creates) the lock file; throws io::InputError naming `dir` if it cannot be written.
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();  // releases the lock (and removes this process's holder record)
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  bool TryLock();
  enum class Shared { kHeld, kBusy, kUnsupported };
  // kUnsupported: the filesystem has no flock (ENOLCK, EOPNOTSUPP); the caller goes on unlocked.
  Shared TryLockShared();

  struct HolderId {
    long pid = 0;      // 0 if unknown
    std::string host;  // the holder's host name; empty if unknown (a lock of an older refshape)
  };
  // The process that last held the lock exclusively (the line in .sweep.lock, for older readers).
  HolderId Holder() const;
  // Records this process as the exclusive holder in .sweep.lock (informative only).
  void WritePid();

  // A recorded holder (DIR/.sweep.holders/).
  struct Record {
    std::string role;          // "sweep", "plan", "merge", "shard I/N", "clean"
    std::string host;          // host name
    std::string pid_namespace; // io::PidNamespace() of the holder
    long pid = 0;
    unsigned long long start = 0;  // clock ticks after boot
    std::string boot;              // io::ProcessIdentity::boot
    std::string since;             // UTC, ISO 8601
    std::filesystem::path file;
  };
  enum class Liveness { kThisProcess, kAlive, kDead, kUnknown };
  // Records this process as a holder in role `role` (after the lock was taken). Throws
  // std::runtime_error if the record cannot be written.
  void Register(const std::string& role);
  // Every record in the folder (unreadable ones skipped), oldest first.
  std::vector<Record> Records() const { return RecordsIn(dir_); }
  static std::vector<Record> RecordsIn(const std::filesystem::path& dir);
  // kAlive / kDead only for a record of this host, boot and PID namespace; kUnknown otherwise.
  static Liveness StateOf(const Record& r);
  // "shard 0/2 on node1 (pid 123, since 2026-12-25T08:40:01Z)".
  static std::string Describe(const Record& r);
  // Removes the records whose holder is provably dead; returns how many.
  std::size_t RemoveDeadRecords() const;
  // Removes the records of host `host` (a host name); returns how many.
  std::size_t RemoveRecordsOfHost(const std::string& host) const;

  // This host's name (gethostname).
  static std::string HostName();
  // "HOST-PIDNS-PID-START" of this process: unique across hosts and PID namespaces.
  static std::string ProcessToken();

 private:
  std::filesystem::path dir_;
  std::filesystem::path path_;
  int fd_ = -1;
  std::optional<io::ScopedTemporary> record_;
};

}  // namespace refshape::experiments
