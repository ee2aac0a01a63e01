// The output mechanism as a property over every kind of target, plus signal clean-up, the stale
// temporary sweep, OutputSet's roll-back and the memory budget. Faults are made without root-only
// tricks: a full disk is RLIMIT_FSIZE with SIGXFSZ ignored, a read-only folder is entered by a
// child that has dropped root, memory limits are RLIMIT_AS or LEAPCAST_MEMORY_LIMIT in a child.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "leapcast/io/memory_budget.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::io {
namespace {

namespace fs = std::filesystem;

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("leapcast_output_file_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_ / "ro", fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Every entry of the test folder, to prove nothing (no temporary) was left.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    return out;
  }
  fs::path dir_;
};

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool is_char_device(const char* p) {
  struct stat st {};
  return ::lstat(p, &st) == 0 && S_ISCHR(st.st_mode);
}

// Runs fn in a forked child and returns its exit status (fn's return value), or 128 + signal.
int in_child(const std::function<int()>& fn) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int rc = 99;
    try {
      rc = fn();
    } catch (...) {
      rc = 98;
    }
    ::_exit(rc);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The error of writing `bytes` to `target`, or "" when it succeeded.
std::string write_error(const std::string& target, const std::string& bytes) {
  try {
    write_file(target, bytes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(OutputFileTest, RegularAndMissingTargetsAreReplacedWhole) {
  const std::string p = path("a.txt");
  EXPECT_EQ(output_kind(p), OutputKind::file);
  EXPECT_EQ(write_error(p, "first"), "");
  EXPECT_EQ(slurp(p), "first");
  EXPECT_EQ(write_error(p, "second, longer"), "");
  EXPECT_EQ(slurp(p), "second, longer");
  EXPECT_EQ(entries(), std::vector<std::string>{"a.txt"});
}

TEST_F(OutputFileTest, FilesInDevShmAreOrdinaryFiles) {
  if (!fs::is_directory("/dev/shm")) GTEST_SKIP() << "no /dev/shm";
  const std::string p = "/dev/shm/leapcast_output_file_test_" + std::to_string(::getpid());
  write_file(p, "one");
  EXPECT_EQ(output_kind(p), OutputKind::file);  // existing regular file: temp + rename
  write_file(p, "two");
  EXPECT_EQ(slurp(p), "two");
  fs::remove(p);
}

TEST_F(OutputFileTest, MissingFolderIsRefusedAndNothingIsCreated) {
  const std::string err = write_error(path("nope/a.txt"), "x");
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
  EXPECT_TRUE(entries().empty());
}

TEST_F(OutputFileTest, FolderSocketAndEmptyNameAreRefused) {
  fs::create_directory(path("sub"));
  EXPECT_NE(write_error(path("sub"), "x").find("is a folder"), std::string::npos);
  EXPECT_NE(write_error("", "x").find("not a file name"), std::string::npos);
  EXPECT_NE(write_error("/proc/sys/vm/overcommit_memory", "x").find("kernel file"),
            std::string::npos);

  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(s, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sock = path("sock");
  ASSERT_LT(sock.size(), sizeof addr.sun_path);
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_NE(write_error(sock, "x").find("is a socket"), std::string::npos);
  ::close(s);
  struct stat st {};
  ASSERT_EQ(::lstat(sock.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));  // not replaced by a regular file
  EXPECT_EQ(entries().size(), 2u);    // sub and sock, no temporary
}

TEST_F(OutputFileTest, CharacterDevicesAreWrittenInPlaceAndTheirErrorsReported) {
  EXPECT_EQ(output_kind("/dev/null"), OutputKind::stream);
  EXPECT_EQ(write_error("/dev/null", std::string(1 << 20, 'x')), "");
  EXPECT_TRUE(is_char_device("/dev/null"));

  const std::string err = write_error("/dev/full", std::string(1 << 16, 'x'));
  EXPECT_NE(err.find("No space left"), std::string::npos) << err;
  EXPECT_TRUE(is_char_device("/dev/full"));
  // No temporary was made in /dev either.
  for (const auto& e : fs::directory_iterator("/dev")) {
    EXPECT_EQ(e.path().filename().string().find(".full.tmp-"), std::string::npos);
    EXPECT_EQ(e.path().filename().string().find(".null.tmp-"), std::string::npos);
  }
}

TEST_F(OutputFileTest, FifoIsWrittenInPlace) {
  const std::string fifo = path("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  const std::string text(300000, 'f');
  EXPECT_EQ(write_error(fifo, text), "");
  reader.join();
  EXPECT_EQ(got, text);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(entries(), std::vector<std::string>{"pipe"});
}

TEST_F(OutputFileTest, DevStdoutRedirectedToAFileWritesIntoThatOpenFile) {
  const std::string p = path("redirected.txt");
  const int rc = in_child([&] {
    const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0) return 10;
    std::printf("before ");
    if (output_kind("/dev/stdout") != OutputKind::stream) return 1;
    write_file("/dev/stdout", "stats ");
    std::printf("after");
    std::fflush(stdout);
    return 0;
  });
  EXPECT_EQ(rc, 0);
  // One shared offset: nothing overwritten, nothing renamed over the file.
  EXPECT_EQ(slurp(p), "before stats after");
  EXPECT_EQ(entries(), std::vector<std::string>{"redirected.txt"});
}

TEST_F(OutputFileTest, StandardOutputIsRecognisedByAnyOfItsNames) {
  const std::string p = path("stdout.txt"), other = path("other.txt");
  write_file(other, "x");
  const int rc = in_child([&] {
    const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0) return 10;
    if (!names_standard_output("/dev/stdout") || !names_standard_output("/dev/fd/1")) return 1;
    if (!names_standard_output(p)) return 2;  // the file stdout is redirected to
    if (names_standard_output(other) || names_standard_output("/dev/stderr")) return 3;
    if (names_standard_output(path("missing.txt"))) return 4;
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

TEST_F(OutputFileTest, SymlinkToAFileKeepsTheLink) {
  const std::string real = path("real.txt"), link = path("link.txt");
  write_file(real, "old");
  fs::create_symlink(real, link);
  EXPECT_EQ(write_error(link, "new"), "");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(real), "new");
}

TEST_F(OutputFileTest, FullDiskFailsAndLeavesNothing) {
  const std::string p = path("big.bin");
  write_file(p, "previous");
  // RLIMIT_FSIZE stands in for a full disk; with SIGXFSZ ignored the write fails with EFBIG.
  const int rc = in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{100000, 100000};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 10;
    const std::string err = write_error(p, std::string(1 << 20, 'b'));
    return err.find("write failed") != std::string::npos ? 0 : 1;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(slurp(p), "previous");  // the old file is untouched
  EXPECT_EQ(entries(), std::vector<std::string>{"big.bin"});
}

TEST_F(OutputFileTest, FullDiskFailsForAVolumeToo) {
  Volume v;
  v.dims = {64, 64, 64};
  v.spacing_mm = {1.0, 1.0, 1.0};
  v.hu.assign(64 * 64 * 64, 7);
  const std::string p = path("v.nrrd");
  const int rc = in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{200000, 200000};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 10;
    try {
      write_volume(v, p);
    } catch (const InputError&) {
      return 0;
    }
    return 1;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_TRUE(entries().empty());
}

TEST_F(OutputFileTest, ReadOnlyFolderIsRefused) {
  fs::create_directory(path("ro"));
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec |
                                  fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(dir_, fs::perms::others_read | fs::perms::others_exec, fs::perm_options::add);
  const std::string target = path("ro/a.txt");
  const int rc = in_child([&] {
    // Root ignores permission bits, so drop to nobody first.
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) return 10;
    const std::string err = write_error(target, "x");
    return err.find("Permission denied") != std::string::npos ? 0 : 1;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_TRUE(fs::is_empty(path("ro")));
}

// A child that opens an AtomicFile on `target`, writes, tells the parent, and waits to be killed.
pid_t start_writer(const std::string& target) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    AtomicFile f(target);
    f.write(std::string(4096, 'w'));
    const char ready = 'r';
    if (::write(fds[1], &ready, 1) != 1) ::_exit(3);
    for (;;) ::pause();
  }
  ::close(fds[1]);
  char c = 0;
  const bool ok = ::read(fds[0], &c, 1) == 1;
  ::close(fds[0]);
  return ok ? pid : -1;
}

size_t temps_of(const fs::path& dir) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  }
  return n;
}

TEST_F(OutputFileTest, SignalsRemoveLiveTemporariesAndASweepRemovesWhatSigkillLeft) {
  const std::string target = path("frame.png");
  for (int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = start_writer(target);
    ASSERT_GT(pid, 0);
    EXPECT_EQ(temps_of(dir_), 1u);
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig;
    EXPECT_EQ(temps_of(dir_), 0u) << "signal " << sig;
  }
  const pid_t pid = start_writer(target);
  ASSERT_GT(pid, 0);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_EQ(temps_of(dir_), 1u);  // SIGKILL cannot be caught
  write_file(target, "later");    // the next write beside it sweeps the leftover
  EXPECT_EQ(entries(), std::vector<std::string>{"frame.png"});
}

TEST_F(OutputFileTest, SweepSparesTemporariesOfLiveProcesses) {
  const std::string target = path("x.nrrd");
  const pid_t pid = start_writer(target);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(sweep_stale_temps(target), 0u);
  // Also a name that only looks like ours is left alone.
  std::ofstream(path(".x.nrrd.tmp-notapid-1")) << "keep";
  EXPECT_EQ(sweep_stale_temps(target), 0u);
  EXPECT_EQ(temps_of(dir_), 2u);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_EQ(sweep_stale_temps(target), 1u);
  EXPECT_TRUE(fs::exists(path(".x.nrrd.tmp-notapid-1")));
}

TEST_F(OutputFileTest, OutputSetRollsBackWhatItCreatedUnlessKept) {
  write_file(path("old.txt"), "old");
  {
    OutputSet set;
    set.folder(path("made/deeper"));
    set.add(path("made/deeper/a.txt"));
    set.add(path("old.txt"));
    set.add("/dev/null");
    write_file(path("made/deeper/a.txt"), "a");
    write_file(path("old.txt"), "replaced");
    // Going out of scope without keep(): the command failed.
  }
  EXPECT_EQ(entries(), std::vector<std::string>{"old.txt"});  // made/ and a.txt are gone
  EXPECT_TRUE(is_char_device("/dev/null"));
  {
    OutputSet set;
    set.folder(path("kept"));
    set.add(path("kept/b.txt"));
    write_file(path("kept/b.txt"), "b");
    set.keep();
  }
  EXPECT_EQ(slurp(path("kept/b.txt")), "b");
}

TEST_F(OutputFileTest, OutputSetChecksEveryTargetBeforeAnyIsWritten) {
  OutputSet set;
  set.add(path("image.png"));
  EXPECT_THROW(set.add(path("missing/stats.json")), InputError);
  write_file(path("file"), "f");
  EXPECT_THROW(set.folder(path("file/sub")), InputError);
}

TEST(MemoryBudget, FormatsBytes) {
  EXPECT_EQ(format_bytes(900), "900 bytes");
  EXPECT_EQ(format_bytes(uint64_t{3} << 29), "1.5 GiB");
  EXPECT_EQ(grid_bytes({2048, 2048, 2048}, 2.0), uint64_t{16} << 30);
  EXPECT_EQ(grid_bytes({100000, 100000, 100000}, 2.0), 2000000000000000ull);
}

TEST(MemoryBudget, EnvironmentCapsOrDisablesTheCheck) {
  const int rc = in_child([] {
    ::setenv("LEAPCAST_MEMORY_LIMIT", "1G", 1);
    const auto lim = usable_memory();
    if (!lim || lim->bytes > (uint64_t{1} << 30)) return 1;
    try {
      check_memory(uint64_t{3} << 30, "phantom colon 2048x2048x2048");
      return 2;
    } catch (const InputError& e) {
      const std::string m = e.what();
      if (m.find("phantom colon 2048x2048x2048 needs 3.0 GiB, this process can use 1.0 GiB "
                 "(LEAPCAST_MEMORY_LIMIT") != 0) {
        return 3;
      }
    }
    check_memory(uint64_t{1} << 20, "small");  // fits: no throw
    ::setenv("LEAPCAST_MEMORY_LIMIT", "off", 1);
    if (usable_memory()) return 4;
    check_memory(~uint64_t{0}, "anything");
    ::setenv("LEAPCAST_MEMORY_LIMIT", "lots", 1);
    try {
      usable_memory();
      return 5;
    } catch (const InputError&) {
    }
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

// AddressSanitizer reserves terabytes of address space up front, so RLIMIT_AS cannot be lowered
// under it without breaking its own allocator.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif

TEST(MemoryBudget, AddressSpaceLimitIsSeen) {
  if (kAsan) GTEST_SKIP() << "RLIMIT_AS cannot be lowered under AddressSanitizer";
  const int rc = in_child([] {
    ::unsetenv("LEAPCAST_MEMORY_LIMIT");
    std::ifstream statm("/proc/self/statm");
    uint64_t pages = 0;
    statm >> pages;
    const uint64_t mapped = pages * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
    const rlimit lim{mapped + (uint64_t{256} << 20), mapped + (uint64_t{256} << 20)};
    if (::setrlimit(RLIMIT_AS, &lim) != 0) return 10;
    const auto got = usable_memory();
    if (!got || got->source != "RLIMIT_AS" || got->bytes > (uint64_t{256} << 20)) return 1;
    try {
      check_memory(uint64_t{1} << 30, "a grid");
    } catch (const InputError& e) {
      return std::string(e.what()).find("(RLIMIT_AS") != std::string::npos ? 0 : 2;
    }
    return 3;
  });
  EXPECT_EQ(rc, 0);
}

TEST_F(OutputFileTest, NrrdHeaderPromisingHugeVolumeIsRefusedBeforeAllocating) {
  const std::string p = path("huge.nhdr");
  {
    std::ofstream h(p);
    h << "NRRD0004\ntype: short\ndimension: 3\nsizes: 2048 2048 2048\nspacings: 1 1 1\n"
         "encoding: raw\nendian: little\ndata file: huge.raw\n\n";
    std::ofstream(path("huge.raw"), std::ios::binary) << std::string(262144, '\0');
  }
  const int rc = in_child([&] {
    ::setenv("LEAPCAST_MEMORY_LIMIT", "2G", 1);
    // Even without the size check, the refusal must come before 32 GiB are asked for.
    const rlimit lim{uint64_t{4} << 30, uint64_t{4} << 30};
    if (!kAsan) ::setrlimit(RLIMIT_AS, &lim);
    try {
      read_volume(p);
    } catch (const InputError&) {
      return 0;
    } catch (const std::bad_alloc&) {
      return 2;
    }
    return 3;
  });
  EXPECT_EQ(rc, 0);
}

}  // namespace
}  // namespace leapcast::io
