// `mpirun -np N mvtf-mpi INPUT --out S.zarr`: the store build of `mvtf store build`
// (bricked levels, derived attributes with halos, per-brick GMMs, §6) split across MPI
// ranks. Rank r builds the boxes and bricks whose index is r modulo N of every phase,
// all ranks write into the one store folder (a shared file system), barriers separate
// the phases (a level reads the level below), and the per-brick ranges and GMM tables
// are combined with MPI_Allreduce (min/max, and sums of tables that are zero outside a
// rank's bricks — exact in floating point). Rank 0 writes the metadata. The result is
// byte-identical to the serial build: every chunk is computed from the same inputs by
// the same code, whichever rank computes it.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <limits>
#include <sstream>

#include "mvtf/core/error.hpp"
#include "mvtf/store/build.hpp"

using namespace mvtf;

namespace {

std::uint64_t parse_bytes(const std::string& s) {
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  const std::string u = s.substr(used);
  const double f = u == "K" ? 1024.0 : u == "M" ? 1024.0 * 1024 : u == "G" ? 1024.0 * 1024 * 1024 : 1.0;
  if (!u.empty() && f == 1.0) throw ArgumentError("unknown unit '" + u + "' (K, M, G)", {}, "--memory");
  return static_cast<std::uint64_t>(v * f);
}

int run(int argc, char** argv, int rank, int size) {
  CLI::App app("Build an mvtf store across MPI ranks (same output as `mvtf store build`)");
  std::string input, out, chunk = "64", codec = "blosc", memory = "2G";
  std::vector<std::string> derive;
  int levels = 0, gmm = 3, gmm_bins = 32, threads = 0;
  app.add_option("INPUT", input, "NRRD, raw (+ .json), SEG-Y or a dataset manifest")->required();
  app.add_option("--out", out, "the store folder, on a file system every rank sees")->required();
  app.add_option("--chunk", chunk, "brick size N or X,Y,Z (default 64)");
  app.add_option("--codec", codec, "blosc (default), blosc-zstd, zstd, none");
  app.add_option("--memory", memory, "memory budget per rank (default 2G)");
  app.add_option("--levels", levels, "pyramid levels (default: until one brick holds a level)");
  app.add_option("--gmm", gmm, "Gaussians per adjacent pair per brick (default 3, 0: none)");
  app.add_option("--gmm-bins", gmm_bins, "joint-histogram bins of the GMM fit (default 32)");
  app.add_option("--threads", threads, "threads per rank (default: all cores)");
  app.add_option("--derive", derive, "ATTR or NAME=ATTR: gradient magnitude of ATTR, with halos; repeatable");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return rank == 0 ? app.exit(e) : (e.get_exit_code() != 0);
  }
  store::BuildOptions o;
  {
    std::vector<std::int64_t> c;
    std::stringstream ss(chunk);
    std::string part;
    while (std::getline(ss, part, ',')) c.push_back(std::stoll(part));
    if (c.size() == 1) o.chunk = {c[0], c[0], c[0]};
    else if (c.size() == 3) o.chunk = {c[0], c[1], c[2]};
    else throw ArgumentError("give N or X,Y,Z", {}, "--chunk");
  }
  o.codec = store::parse_codec(codec);
  o.memory_budget = parse_bytes(memory);
  o.levels = levels;
  o.gmm_components = gmm;
  o.gmm_bins = gmm_bins;
  o.threads = threads;

  // Rank 0 inflates a gzip source first; the others then read its scratch copy.
  const std::string scratch = out + ".scratch";
  std::shared_ptr<const store::VolumeSource> source;
  if (rank == 0) source = store::open_source(input, scratch);
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank != 0) source = store::open_source(input, scratch + "." + std::to_string(rank));
  if (!derive.empty()) {
    std::vector<store::Derivation> d;
    for (const auto& t : derive) d.push_back(store::parse_derivation(t, *source));
    source = store::derived_source(source, std::move(d));
  }
  const double t0 = MPI_Wtime();
  store::StoreBuilder b(*source, out, o);
  if (rank == 0) b.prepare(true);
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank != 0) b.prepare(false);

  std::vector<Range> bricks = b.build_level0(rank, size);
  std::vector<float> mins(bricks.size()), maxs(bricks.size());
  for (std::size_t i = 0; i < bricks.size(); ++i) {
    mins[i] = bricks[i].min;
    maxs[i] = bricks[i].max;
  }
  MPI_Allreduce(MPI_IN_PLACE, mins.data(), static_cast<int>(mins.size()), MPI_FLOAT, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, maxs.data(), static_cast<int>(maxs.size()), MPI_FLOAT, MPI_MAX, MPI_COMM_WORLD);
  for (std::size_t i = 0; i < bricks.size(); ++i) bricks[i] = {mins[i], maxs[i]};
  for (int l = 1; l < b.info().levels; ++l) {
    MPI_Barrier(MPI_COMM_WORLD);
    b.build_level(l, rank, size);
  }
  std::vector<store::BrickGaussian> gmms;
  if (b.info().gmm_components > 0) {
    gmms = b.fit_gmms(b.attribute_ranges(bricks), rank, size);
    static_assert(sizeof(store::BrickGaussian) == 6 * sizeof(float));
    MPI_Allreduce(MPI_IN_PLACE, gmms.data(), static_cast<int>(gmms.size() * 6), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) {
    b.finish(bricks, gmms);
    std::error_code ec;
    std::filesystem::remove_all(scratch, ec);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank != 0) {
    std::error_code ec;
    std::filesystem::remove_all(scratch + "." + std::to_string(rank), ec);
  }
  std::uint64_t written = b.report().chunks_written, total = 0;
  MPI_Reduce(&written, &total, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("%s: %d ranks, %llu chunks written, %.1f MB in %.2f s (%.0f MB/s)\n", out.c_str(), size,
                static_cast<unsigned long long>(total), static_cast<double>(b.report().source_bytes) / 1e6,
                MPI_Wtime() - t0, static_cast<double>(b.report().source_bytes) / 1e6 / (MPI_Wtime() - t0));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int rc = 0;
  try {
    rc = run(argc, argv, rank, size);
  } catch (const Error& e) {
    std::fprintf(stderr, "mvtf-mpi (rank %d): error: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mvtf-mpi (rank %d): error: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return rc;
}
