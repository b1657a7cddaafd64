#include "navforge/dist/dist.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"

#if NAVFORGE_WITH_MPI
// The C API only: Open MPI's deprecated C++ bindings would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace navforge {

bool built_with_mpi() { return NAVFORGE_WITH_MPI; }

namespace {
// The process count mpirun (Open MPI, or a PMI launcher) says this process belongs to.
int launcher_size() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return 0;
}

class Session {
 public:
  Session(int* argc, char*** argv) {
    const int n = launcher_size();
#if NAVFORGE_WITH_MPI
    if (n > 0) {
      MPI_Init(argc, argv);
      MPI_Comm_rank(MPI_COMM_WORLD, &ranks_.rank);
      MPI_Comm_size(MPI_COMM_WORLD, &ranks_.size);
      ranks_.mpi = true;
    }
#else
    (void)argc, (void)argv;
    if (n > 1) unsupported_ = true;
#endif
  }
  ~Session() {
#if NAVFORGE_WITH_MPI
    if (ranks_.mpi) MPI_Finalize();
#endif
  }
  const Ranks& ranks() const { return ranks_; }
  bool unsupported() const { return unsupported_; }

 private:
  Ranks ranks_;
  bool unsupported_ = false;
};
}  // namespace

std::vector<std::string> all_gather(const Ranks& r, const std::string& mine) {
  if (!r.mpi || r.size == 1) return {mine};
#if NAVFORGE_WITH_MPI
  int len = int(mine.size());
  std::vector<int> lens(size_t(r.size)), offsets(size_t(r.size));
  MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, MPI_COMM_WORLD);
  int total = 0;
  for (int i = 0; i < r.size; ++i) offsets[size_t(i)] = total, total += lens[size_t(i)];
  std::string all(size_t(total), '\0');
  MPI_Allgatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (int i = 0; i < r.size; ++i) out.push_back(all.substr(size_t(offsets[size_t(i)]), size_t(lens[size_t(i)])));
  return out;
#else
  return {mine};
#endif
}

void barrier(const Ranks& r) {
#if NAVFORGE_WITH_MPI
  if (r.mpi && r.size > 1) MPI_Barrier(MPI_COMM_WORLD);
#else
  (void)r;
#endif
}

void add_shard_options(CLI::App& app, int* shard, int* num_shards, const std::string& share) {
  app.add_option("--shard", *shard, "this process's index I: " + share)->capture_default_str();
  app.add_option("--num-shards", *num_shards, "processes N sharing the work (under mpirun: leave out, the ranks are)")
      ->capture_default_str();
}

void print_shard_progress(const char* tool, int shard, int num_shards, int64_t written, int64_t reused, bool complete) {
  std::fprintf(stderr, "%s: shard %d of %d: %lld shards written, %lld kept from an earlier run%s\n", tool, shard, num_shards,
               (long long)written, (long long)reused, complete ? "; set complete" : "; waiting for the other shards");
}

void apply_ranks(const Ranks& r, int* shard, int* num_shards) {
  if (r.size <= 1) return;
  if (*num_shards != 1 && (*num_shards != r.size || *shard != r.rank))
    throw InputError("", "--shard/--num-shards", "disagree with mpirun's " + std::to_string(r.size) +
                                                      " ranks (under mpirun, leave them out: rank r is shard r)");
  *shard = r.rank;
  *num_shards = r.size;
}

namespace {
// Runs f, returning "" or what it threw (the exception kept in *failure).
std::string attempt(const std::function<void()>& f, std::exception_ptr* failure) {
  try {
    f();
  } catch (const std::exception& e) {
    *failure = std::current_exception();
    return e.what();
  }
  return "";
}

// Every rank calls it with what it threw (or nothing): rethrows its own error naming the rank,
// or, if another rank failed, an InputError naming that rank. Returns only when none failed.
void agree(const Ranks& r, std::exception_ptr failure, const std::string& message) {
  const std::vector<std::string> notes = all_gather(r, failure ? "F" + message : "");
  const std::string who = "rank " + std::to_string(r.rank) + " of " + std::to_string(r.size);
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const InputError& e) {
      throw InputError(e.file(), e.record().empty() ? who : who + ": " + e.record(), e.message());
    } catch (const std::exception& e) {
      throw std::runtime_error(who + ": " + e.what());
    }
  }
  std::string failed;
  for (size_t i = 0; i < notes.size(); ++i)
    if (!notes[i].empty()) failed += (failed.empty() ? "" : "; ") + ("rank " + std::to_string(i) + ": " + notes[i].substr(1));
  if (!failed.empty()) throw InputError("", who, "stopped because another rank failed (" + failed + ")");
}
}  // namespace

int stage_main(CLI::App& app, int argc, char** argv, const std::function<void(const Ranks&)>& work,
               const std::function<void(const Ranks&)>& finish) {
  Session session(&argc, &argv);
  const Ranks r = session.ranks();
  return tool_main(app, argc, argv, [&] {
    if (session.unsupported())
      throw InputError("", "mpirun", "this build has no MPI (configure with Open MPI installed: libopenmpi-dev)");
    if (r.size == 1) {
      work(r);
      if (finish) finish(r);
      return;
    }
    // Each rank does its part; whatever happens, the ranks meet once to compare, then once more
    // after rank 0 has joined the parts.
    std::exception_ptr failure;
    std::string message = attempt([&] { work(r); }, &failure);
    agree(r, failure, message);
    if (r.root() && finish) message = attempt([&] { finish(r); }, &failure);
    agree(r, failure, message);
  });
}

int sharded_stage_main(CLI::App& app, int argc, char** argv, const std::function<void(const Ranks&, bool finish)>& run) {
  return stage_main(
      app, argc, argv, [&](const Ranks& r) { run(r, r.size == 1); },
      [&](const Ranks& r) {
        if (r.size > 1) run(r, true);
      });
}

std::string rank_part(const std::string& out, const Ranks& r) {
  return out + ".part-" + std::to_string(r.rank) + "-of-" + std::to_string(r.size) + ".json";
}

bool have_rank_part(const std::string& out, const Ranks& r, const std::string& run) {
  const std::string part = rank_part(out, r);
  return std::filesystem::exists(part) && std::filesystem::exists(part + ".run") && read_file(part + ".run") == run + "\n";
}

void write_rank_part(const std::string& out, const Ranks& r, const std::string& run, const std::vector<R2RPath>& paths) {
  const std::string part = rank_part(out, r);
  write_r2r(part, paths);
  write_file_atomic(part + ".run", run + "\n");
}

void join_rank_parts(const std::string& out, const Ranks& r) {
  std::vector<R2RPath> all;
  for (int k = 0; k < r.size; ++k) {
    const std::vector<R2RPath> part = read_r2r(rank_part(out, Ranks{k, r.size, r.mpi}));
    all.insert(all.end(), part.begin(), part.end());
  }
  write_r2r(out, all);
  for (int k = 0; k < r.size; ++k) {
    const std::string part = rank_part(out, Ranks{k, r.size, r.mpi});
    std::filesystem::remove(part);
    std::filesystem::remove(part + ".run");
  }
}

}  // namespace navforge
