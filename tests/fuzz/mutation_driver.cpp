// vibrheo_fuzz_mutations: the seeded random-mutation driver of the fuzz harnesses, one ctest per harness in the
// normal test suite (no clang, no libFuzzer needed; docs/reliability.md, "Sanitizers and fuzzing").
//
//   vibrheo_fuzz_mutations --harness NAME [--iterations N] [--seed S] [--time-budget SECONDS]
//                          [--input-timeout SECONDS] [--findings DIR] [--regressions DIR]... SEED_FILE_OR_DIR...
//   vibrheo_fuzz_mutations --harness NAME --replay FILE...   (e.g. a libFuzzer crash file, a regression)
//   vibrheo_fuzz_mutations --harness NAME --write-mutation K FILE   (the K-th mutated input, for a report)
//   vibrheo_fuzz_mutations --write-generated-seeds DIR       (the seeds made with the project's writers: DIR/NAME/)
//   vibrheo_fuzz_mutations --list
//
// A run: every regression file (tests/fuzz/regressions/NAME/), every seed as it is, then N mutated inputs.
// Input k is seed k mod (number of seeds) with 1-4 mutations drawn from a generator seeded by (S, k) alone, so a
// run is reproducible input by input on any machine: bit flips, interesting bytes, truncation, deletion and
// insertion of bytes or of interesting tokens ("1e999", "-1", "nan", "[[grid]]", "\"", ...), token and line
// duplication, interesting numbers in place of numbers, splices of another seed. For the *_edits harnesses the
// input is an edit script: random bytes, mutated the same way.
//
// Everything that is not an expected input error (fuzz_harness.hpp) is a finding, saved under --findings (a
// file per distinct finding, with a .txt saying what happened) and counted; the run fails when there is one.
// A crash, an abort or a sanitizer report saves the input being run before the process dies; an input that runs
// longer than --input-timeout is a hang, saved the same way. --time-budget stops the mutations early (with a
// note) so that a slow machine keeps the test's time bounded; every seed and regression still runs.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <typeinfo>
#include <vector>

#include <cxxabi.h>

#include "fuzz_harness.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VIBRHEO_FUZZ_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define VIBRHEO_FUZZ_ASAN 1
#endif

#ifdef VIBRHEO_FUZZ_ASAN
#include <sanitizer/common_interface_defs.h>
// A huge allocation (a length read from the input) fails as std::bad_alloc, a finding the driver reports with
// its input, rather than taking the machine's memory; the environment's ASAN_OPTIONS come on top of these.
extern "C" const char* __asan_default_options() { return "max_allocation_size_mb=4096:allocator_may_return_null=1"; }
#endif

namespace fs = std::filesystem;
using namespace vibrheo::fuzz;
using Clock = std::chrono::steady_clock;

namespace {

// ---------------------------------------------------------------------------------------------------------
// Deterministic random numbers (splitmix64: the same sequence with every compiler and library).

struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool one_in(std::size_t n) { return below(n) == 0; }
};

using Input = std::vector<std::uint8_t>;

const char* const tokens[] = {
    "1e999", "-1e999", "1e308", "-1", "0", "-0", "nan", "inf", "-inf", "+inf", "1e-320", "4294967297",
    "9223372036854775807", "9223372036854775808", "-9223372036854775809", "18446744073709551616", "0x7fffffff",
    "1.7976931348623157e308", "2.5e-308", "\"", "'", "\"\"\"", "'''", "[", "]", "{", "}", "[[", "]]", ",", "=", ":",
    "\n", "\r\n", "\t", " ", "#", "\\", "\\u0000", "\\uD800", "null", "true", "false", "[]", "{}", "[[grid]]",
    "[[list]]", "[cell]", "[sweep]", "[motion]", "[geometry]", "[shaking]", "[law]", "[numerics]",
    "{from = 1e-3, to = 1, n = 100000, spacing = \"log\"}", "record = \"x.csv\"", "file = \"/dev/null\"",
    "t_s,a_m_s2\n", "t,a\n", "t_s,a_g\n", "t_s,A_m,f_Hz\n", "0,0\n", "1e-300,0\n", "1e300,1\n", "0,0,0\n",
    "\xff", "\xc3\x28", "\xef\xbb\xbf", "" /* one NUL byte: token() */};
constexpr std::size_t n_tokens = sizeof tokens / sizeof tokens[0];

const char* const numbers[] = {"0", "-1", "1", "1e999", "-1e999", "1e308", "1e-308", "5e-324", "nan", "inf",
                               "4294967297", "9223372036854775807", "-9223372036854775808", "18446744073709551616",
                               "100000", "1e6", "1e12", "0.0", "-0.0", "2", "3", "65536", "1e-12", "0.5"};
constexpr std::size_t n_numbers = sizeof numbers / sizeof numbers[0];

std::string_view token(std::size_t i) {
  // The last entry is one NUL byte (a C string cannot say its length).
  return i == n_tokens - 1 ? std::string_view("\0", 1) : std::string_view(tokens[i]);
}

void insert(Input& in, std::size_t at, std::string_view s) {
  in.insert(in.begin() + static_cast<std::ptrdiff_t>(std::min(at, in.size())), s.begin(), s.end());
}

bool is_number_char(std::uint8_t c) {
  return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
}
bool is_space(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// One mutation of `in`; `other` is another seed for splices.
void mutate_once(Input& in, const Input& other, Rng& rng, bool text) {
  const std::size_t n = in.size();
  const std::size_t kind = rng.below(text ? 11 : 7);
  switch (kind) {
    case 0:  // bit flip
      if (n) in[rng.below(n)] ^= static_cast<std::uint8_t>(1u << rng.below(8));
      break;
    case 1: {  // an interesting byte
      const std::uint8_t bytes[] = {0, 0xff, 0x7f, 0x80, 0x01, 0xfe, '\n', '"', '0', '9', '-', '.'};
      if (n) in[rng.below(n)] = bytes[rng.below(sizeof bytes)];
      break;
    }
    case 2:  // truncation
      if (n) in.resize(rng.below(n));
      break;
    case 3: {  // a deleted range
      if (!n) break;
      const std::size_t at = rng.below(n), len = 1 + rng.below(std::min<std::size_t>(n - at, 32));
      in.erase(in.begin() + static_cast<std::ptrdiff_t>(at), in.begin() + static_cast<std::ptrdiff_t>(at + len));
      break;
    }
    case 4: {  // random bytes inserted
      const std::size_t at = rng.below(n + 1), len = 1 + rng.below(8);
      Input bytes(len);
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng.next());
      in.insert(in.begin() + static_cast<std::ptrdiff_t>(at), bytes.begin(), bytes.end());
      break;
    }
    case 5: {  // a little-endian 2-, 4- or 8-byte field overwritten with an interesting value (sizes, offsets)
      if (n < 8) break;
      const std::uint64_t values[] = {0, ~0ULL, 1, 0x7fffffffffffffffULL, 0x80000000ULL, 0xffffffffULL, 0x100000000ULL,
                                      0x8000000000000000ULL, 4096, 65536};
      const std::uint64_t v = values[rng.below(sizeof values / sizeof values[0])];
      const std::size_t width = std::size_t{2} << rng.below(3), at = rng.below(n - width + 1);
      for (std::size_t b = 0; b < width; ++b) in[at + b] = static_cast<std::uint8_t>(v >> (8 * b));
      break;
    }
    case 6: {  // a splice: a chunk of the other seed in place of a chunk of this one
      if (other.empty() || !n) break;
      const std::size_t from = rng.below(other.size()), len = 1 + rng.below(std::min<std::size_t>(other.size() - from, 256));
      const std::size_t at = rng.below(n);
      const std::size_t cut = std::min(n - at, rng.below(len + 1));
      in.erase(in.begin() + static_cast<std::ptrdiff_t>(at), in.begin() + static_cast<std::ptrdiff_t>(at + cut));
      in.insert(in.begin() + static_cast<std::ptrdiff_t>(at), other.begin() + static_cast<std::ptrdiff_t>(from),
                other.begin() + static_cast<std::ptrdiff_t>(from + len));
      break;
    }
    case 7:  // an interesting token inserted
      insert(in, rng.below(n + 1), token(rng.below(n_tokens)));
      break;
    case 8: {  // a number replaced by an interesting one
      if (!n) break;
      std::size_t at = rng.below(n), tries = 0;
      while (tries++ < n && !(in[at] >= '0' && in[at] <= '9')) at = (at + 1) % n;
      if (!(in[at] >= '0' && in[at] <= '9')) break;
      std::size_t b = at, e = at;
      while (b > 0 && is_number_char(in[b - 1])) --b;
      while (e < n && is_number_char(in[e])) ++e;
      in.erase(in.begin() + static_cast<std::ptrdiff_t>(b), in.begin() + static_cast<std::ptrdiff_t>(e));
      insert(in, b, numbers[rng.below(n_numbers)]);
      break;
    }
    case 9: {  // a token (a run of non-space bytes) duplicated next to itself, or somewhere else
      if (!n) break;
      std::size_t at = rng.below(n);
      while (at < n && is_space(in[at])) ++at;
      if (at == n) break;
      std::size_t b = at, e = at;
      while (b > 0 && !is_space(in[b - 1])) --b;
      while (e < n && !is_space(in[e])) ++e;
      const Input tok(in.begin() + static_cast<std::ptrdiff_t>(b), in.begin() + static_cast<std::ptrdiff_t>(e));
      const std::size_t where = rng.one_in(2) ? e : rng.below(n + 1);
      in.insert(in.begin() + static_cast<std::ptrdiff_t>(where), tok.begin(), tok.end());
      break;
    }
    case 10: {  // a whole line duplicated (a repeated key or table), or swapped with the next
      if (!n) break;
      std::size_t b = rng.below(n);
      while (b > 0 && in[b - 1] != '\n') --b;
      std::size_t e = b;
      while (e < n && in[e] != '\n') ++e;
      if (e < n) ++e;
      const Input line(in.begin() + static_cast<std::ptrdiff_t>(b), in.begin() + static_cast<std::ptrdiff_t>(e));
      if (rng.one_in(3) && e < n) {
        std::size_t e2 = e;
        while (e2 < n && in[e2] != '\n') ++e2;
        if (e2 < n) ++e2;
        Input next(in.begin() + static_cast<std::ptrdiff_t>(e), in.begin() + static_cast<std::ptrdiff_t>(e2));
        in.erase(in.begin() + static_cast<std::ptrdiff_t>(b), in.begin() + static_cast<std::ptrdiff_t>(e2));
        next.insert(next.end(), line.begin(), line.end());
        in.insert(in.begin() + static_cast<std::ptrdiff_t>(b), next.begin(), next.end());
      } else {
        in.insert(in.begin() + static_cast<std::ptrdiff_t>(e), line.begin(), line.end());
      }
      break;
    }
  }
}

// The k-th input of a run with seed S: seed k mod the number of seeds, mutated 1-4 times (1-8 for edit
// scripts, whose "seeds" are random scripts).
Input mutation(const std::vector<Input>& seeds, InputKind kind, std::uint64_t run_seed, std::uint64_t k) {
  Rng rng{run_seed * 0x100000001b3ULL ^ (k + 1) * 0x9e3779b97f4a7c15ULL};
  rng.next();
  Input in;
  if (kind == InputKind::hdf5_edits) {
    in.resize(1 + rng.below(24));
    for (auto& b : in) b = static_cast<std::uint8_t>(rng.next());
    return in;
  }
  in = seeds[k % seeds.size()];
  const Input& other = seeds[rng.below(seeds.size())];
  const std::size_t count = 1 + rng.below(4);
  for (std::size_t m = 0; m < count; ++m) mutate_once(in, other, rng, kind == InputKind::text);
  return in;
}

// ---------------------------------------------------------------------------------------------------------
// The input being run, for the crash and hang reports (written from a signal handler: plain buffers only).

std::atomic<const Input*> current_input{nullptr};
std::atomic<std::int64_t> current_started_ns{0};  // 0: no input running
char crash_path[4096] = "";  // where a crash writes the input
char current_label[256] = "";

void write_current_input(const char* why) {
  const Input* in = current_input.load();
  if (!in || !crash_path[0]) return;
  const int fd = ::open(crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    std::size_t done = 0;
    while (done < in->size()) {
      const ssize_t w = ::write(fd, in->data() + done, in->size() - done);
      if (w <= 0) break;
      done += static_cast<std::size_t>(w);
    }
    ::close(fd);
  }
  const char* parts[] = {"\nvibrheo_fuzz_mutations: ", why, " on ", current_label, "; the input is saved as ",
                         crash_path, "\n"};
  for (const char* p : parts) {
    const ssize_t ignored = ::write(2, p, std::strlen(p));
    (void)ignored;
  }
}

extern "C" void on_fatal_signal(int sig) {
  write_current_input(sig == SIGSEGV ? "SIGSEGV" : sig == SIGABRT ? "SIGABRT" : sig == SIGFPE ? "SIGFPE"
                      : sig == SIGBUS ? "SIGBUS" : "a fatal signal");
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

#ifdef VIBRHEO_FUZZ_ASAN
extern "C" void on_sanitizer_death() { write_current_input("a sanitizer report"); }
#endif

void install_crash_handlers() {
  for (const int sig : {SIGSEGV, SIGABRT, SIGFPE, SIGBUS, SIGILL}) {
    struct sigaction sa {};
    sa.sa_handler = on_fatal_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_NODEFER;
    // ASan and UBSan install their own SIGSEGV/SIGBUS/SIGFPE handlers (and report through the death callback).
#ifdef VIBRHEO_FUZZ_ASAN
    if (sig != SIGABRT) continue;
#endif
    ::sigaction(sig, &sa, nullptr);
  }
#ifdef VIBRHEO_FUZZ_ASAN
  __sanitizer_set_death_callback(on_sanitizer_death);
#endif
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// A thread that ends the process when one input runs longer than the limit (a hang or an explosion of work).
void start_watchdog(double limit_s) {
  std::thread([limit_s] {
    while (true) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const std::int64_t start = current_started_ns.load();
      if (start != 0 && static_cast<double>(now_ns() - start) * 1e-9 > limit_s) {
        write_current_input("a hang (input timeout)");
        std::fprintf(stderr, "vibrheo_fuzz_mutations: FINDING: one input ran longer than %g s\n", limit_s);
        std::_Exit(3);
      }
    }
  }).detach();
}

// ---------------------------------------------------------------------------------------------------------

Input read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return Input(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& p, const Input& in) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(in.data()), static_cast<std::streamsize>(in.size()));
}

// Files of a list of files and folders (folders: their regular files, sorted, recursively).
std::vector<fs::path> expand(const std::vector<std::string>& paths) {
  std::vector<fs::path> out;
  for (const auto& p : paths) {
    if (fs::is_directory(p)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::recursive_directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::exists(p)) {
      out.push_back(p);
    } else {
      throw std::runtime_error("no such seed or regression file or folder: " + p);
    }
  }
  return out;
}

std::string type_name(const std::type_info& t) {
  int status = 0;
  char* name = abi::__cxa_demangle(t.name(), nullptr, nullptr, &status);
  std::string out = status == 0 && name ? name : t.name();
  std::free(name);
  return out;
}

std::uint64_t fnv1a(const Input& in) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const auto b : in) h = (h ^ b) * 0x100000001b3ULL;
  return h;
}

struct Findings {
  std::string harness;
  fs::path dir;
  std::map<std::string, std::size_t> distinct;  // "type: message head" -> count
  std::size_t total = 0;

  void add(const std::string& label, const std::string& type, const std::string& message, const Input& input) {
    ++total;
    const std::string key = type + ": " + message.substr(0, 80);
    if (distinct[key]++ > 0) return;
    char hash[20];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(input)));
    const fs::path file = dir / (harness + "-" + hash);
    if (!dir.empty()) {
      write_file(file, input);
      std::ofstream(file.string() + ".txt") << "harness " << harness << "\ninput " << label << "\n" << type << ": "
                                            << message << "\n";
    }
    std::cerr << "FINDING [" << harness << "] " << label << ": " << type << ": " << message << "\n"
              << "  input saved as " << (dir.empty() ? "(no --findings folder)" : file.string()) << "\n";
  }
};

// Runs one input; a non-input-error exception is a finding. True when the parser accepted the input.
bool run_one(const Harness& h, const Input& in, const std::string& label, Findings& findings) {
  bool accepted = false;
  std::snprintf(current_label, sizeof current_label, "%s", label.c_str());
  current_input.store(&in);
  current_started_ns.store(now_ns());
  try {
    accepted = run_harness(h, Bytes(in.data(), in.size()));
  } catch (const Finding& e) {
    findings.add(label, "Finding", e.what(), in);
  } catch (const std::exception& e) {
    findings.add(label, "uncaught " + type_name(typeid(e)), e.what(), in);
  } catch (...) {
    findings.add(label, "uncaught non-std exception", "", in);
  }
  current_started_ns.store(0);
  current_input.store(nullptr);
  return accepted;
}

int usage() {
  std::cerr << "usage: vibrheo_fuzz_mutations --harness NAME [--iterations N] [--seed S] [--time-budget S]\n"
               "         [--input-timeout S] [--findings DIR] [--regressions DIR]... [--run-record-model FILE]...\n"
               "         [--dataset-model FILE]... [--scene-origin PATH] [--field-scene-origin PATH]\n"
               "         [--sweep-origin PATH] [--no-generated-seeds] SEED...\n"
               "       vibrheo_fuzz_mutations --harness NAME [options] --replay FILE...\n"
               "       vibrheo_fuzz_mutations --harness NAME [options] --write-mutation K FILE SEED...\n"
               "       vibrheo_fuzz_mutations --write-generated-seeds DIR\n"
               "       vibrheo_fuzz_mutations --list\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string harness_name, findings_dir, write_mutation_file;
  std::vector<std::string> seeds_given, regressions_given, replay;
  std::uint64_t iterations = 2000, run_seed = 1, write_mutation_k = 0;
  double time_budget = 60.0, input_timeout = 20.0;
  bool write_mutation = false, no_generated = false;
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
        return args[++i];
      };
      if (a == "--list") {
        for (const auto& h : harnesses()) std::cout << h.name << "\t" << h.what << "\n";
        return 0;
      } else if (a == "--write-generated-seeds") {
        const fs::path dir = value();
        for (const auto& h : harnesses()) write_generated_seeds(h.name, dir);
        return 0;
      } else if (a == "--harness") {
        harness_name = value();
      } else if (a == "--iterations") {
        iterations = std::stoull(value());
      } else if (a == "--seed") {
        run_seed = std::stoull(value());
      } else if (a == "--time-budget") {
        time_budget = std::stod(value());
      } else if (a == "--input-timeout") {
        input_timeout = std::stod(value());
      } else if (a == "--findings") {
        findings_dir = value();
      } else if (a == "--regressions") {
        regressions_given.push_back(value());
      } else if (a == "--run-record-model") {
        settings().run_record_models.push_back(value());
      } else if (a == "--dataset-model") {
        settings().dataset_models.push_back(value());
      } else if (a == "--scene-origin") {
        settings().fem_scene_origin = value();
      } else if (a == "--field-scene-origin") {
        settings().field_scene_origin = value();
      } else if (a == "--sweep-origin") {
        settings().sweep_origin = value();
      } else if (a == "--no-generated-seeds") {
        no_generated = true;
      } else if (a == "--replay") {
        while (i + 1 < args.size()) replay.push_back(args[++i]);
      } else if (a == "--write-mutation") {
        write_mutation = true;
        write_mutation_k = std::stoull(value());
        write_mutation_file = value();
      } else if (!a.empty() && a[0] == '-') {
        std::cerr << "unknown option " << a << "\n";
        return usage();
      } else {
        seeds_given.push_back(a);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "vibrheo_fuzz_mutations: " << e.what() << "\n";
    return usage();
  }
  const Harness* h = find_harness(harness_name);
  if (!h) {
    std::cerr << "vibrheo_fuzz_mutations: no harness '" << harness_name << "' (--list)\n";
    return usage();
  }

  // The generated seeds; for the *_edits harnesses, the models their scripts edit. (A generated run record
  // differs from run to run, in its wall-clock times and HDF5's object times: a finding's input is the file
  // saved, not the mutation's number; --no-generated-seeds leaves them out, e.g. to mutate a fixed file.)
  const bool generate = !no_generated && (replay.empty() || h->kind == InputKind::hdf5_edits);
  const std::vector<fs::path> generated =
      generate ? write_generated_seeds(h->name, fs::path(scratch_dir()) / "generated") : std::vector<fs::path>{};
  for (const auto& p : generated) {
    if (std::string(h->name) == "run_record_edits") settings().run_record_models.push_back(p.string());
    if (std::string(h->name) == "dataset_edits") settings().dataset_models.push_back(p.string());
  }

  std::vector<Input> seeds;
  std::vector<std::string> seed_names;
  try {
    for (const auto& p : expand(seeds_given)) {
      seeds.push_back(read_file(p));
      seed_names.push_back(p.string());
    }
  } catch (const std::exception& e) {
    std::cerr << "vibrheo_fuzz_mutations: " << e.what() << "\n";
    return 2;
  }
  if (h->kind != InputKind::hdf5_edits)
    for (const auto& p : generated) {
      seeds.push_back(read_file(p));
      seed_names.push_back(p.string() + " (generated)");
    }
  if (h->kind == InputKind::hdf5_edits) {
    seeds.insert(seeds.begin(), Input{});  // the unedited model
    seed_names.insert(seed_names.begin(), "(the unedited model)");
  }
  if (seeds.empty() && replay.empty()) {
    std::cerr << "vibrheo_fuzz_mutations: no seed input\n";
    return 2;
  }

  if (write_mutation) {
    write_file(write_mutation_file, mutation(seeds, h->kind, run_seed, write_mutation_k));
    return 0;
  }

  if (!findings_dir.empty()) {
    fs::create_directories(findings_dir);
    std::snprintf(crash_path, sizeof crash_path, "%s",
                  (fs::path(findings_dir) / (harness_name + "-crash-seed" + std::to_string(run_seed))).c_str());
  } else {
    std::snprintf(crash_path, sizeof crash_path, "%s",
                  (fs::path(scratch_dir()) / (harness_name + "-crash-seed" + std::to_string(run_seed))).c_str());
  }
#ifndef VIBRHEO_FUZZ_ASAN
  // Without ASan (which reserves terabytes of address space), a 4 GiB address-space limit makes an input that
  // asks for a huge allocation fail with std::bad_alloc: a finding, reported with its input.
  {
    rlimit limit{};
    if (::getrlimit(RLIMIT_AS, &limit) == 0 && (limit.rlim_cur == RLIM_INFINITY || limit.rlim_cur > (4ULL << 30))) {
      limit.rlim_cur = 4ULL << 30;
      ::setrlimit(RLIMIT_AS, &limit);
    }
  }
#endif
  install_crash_handlers();
  start_watchdog(input_timeout);

  Findings findings{harness_name, findings_dir, {}, 0};
  const auto start = Clock::now();
  std::size_t regressions = 0;

  if (!replay.empty()) {
    for (const auto& p : expand(replay)) run_one(*h, read_file(p), p.string(), findings);
    std::cout << harness_name << ": " << replay.size() << " input(s) replayed, " << findings.total << " finding(s)\n";
    return findings.total ? 1 : 0;
  }

  try {
    std::vector<std::string> existing;  // a harness without regressions yet has no folder
    for (const auto& r : regressions_given)
      if (fs::exists(r)) existing.push_back(r);
    for (const auto& p : expand(existing)) {
      if (p.extension() == ".txt" || p.extension() == ".md") continue;  // a regression's notes
      run_one(*h, read_file(p), "regression " + p.string(), findings);
      ++regressions;
    }
  } catch (const std::exception& e) {
    std::cerr << "vibrheo_fuzz_mutations: " << e.what() << "\n";
    return 2;
  }
  std::size_t seeds_accepted = 0, mutations_accepted = 0;
  for (std::size_t i = 0; i < seeds.size(); ++i)
    if (run_one(*h, seeds[i], "seed " + seed_names[i], findings)) ++seeds_accepted;

  std::uint64_t done = 0;
  bool out_of_time = false;
  for (std::uint64_t k = 0; k < iterations; ++k) {
    if ((k & 15) == 0 && std::chrono::duration<double>(Clock::now() - start).count() > time_budget) {
      out_of_time = true;
      break;
    }
    const Input in = mutation(seeds, h->kind, run_seed, k);
    if (run_one(*h, in, "mutation " + std::to_string(k) + " (--seed " + std::to_string(run_seed) +
                            ", --write-mutation " + std::to_string(k) + ")", findings))
      ++mutations_accepted;
    ++done;
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::cout << harness_name << ": " << regressions << " regression(s), " << seeds.size() << " seed(s) ("
            << seeds_accepted << " accepted), " << done << " mutation(s) (" << mutations_accepted << " accepted) in "
            << seconds << " s; " << findings.total << " finding(s)";
  if (out_of_time)
    std::cout << " (stopped at the --time-budget of " << time_budget << " s: " << iterations - done
              << " mutation(s) not run)";
  std::cout << "\n";
  for (const auto& [key, count] : findings.distinct) std::cout << "  " << count << " x " << key << "\n";
  return findings.total ? 1 : 0;
}
