// viaface batch: stimulus sets from a plan — each item made by a worker process (this binary's
// hidden `batch item`), which renders the source with `say` or `animate` and makes its
// condition; resumable, parallel (--jobs), sharded across machines (--shard), merged.
#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/corpus/audio.h"
#include "viaface/synth/batch_item.h"
#include "viaface/synth/batch_plan.h"

extern char** environ;

namespace viaface::tools {

// Named, not anonymous: the CLI is a unity build (see command_animate.cpp).
namespace batch_command {

namespace fs = std::filesystem;

// Options passed through to every say / animate a worker runs.
struct RenderArgs {
  std::string codex, acoustic_model, assets, preset = "veryfast";
};

struct BatchArgs {
  std::string plan, output, shard = "0/1", id;
  int jobs = 1;
  bool fail_fast = false;
  RenderArgs render;
};

fs::path StateDir(const fs::path& dir) { return dir / ".batch"; }
fs::path RecordPath(const fs::path& dir, const std::string& id) { return StateDir(dir) / "records" / (id + ".json"); }
fs::path StatsPath(const fs::path& dir, const std::string& id) { return StateDir(dir) / "stats" / (id + ".json"); }
fs::path WorkDir(const fs::path& dir, const std::string& id) { return StateDir(dir) / "work" / id; }

std::string SelfPath() { return fs::read_symlink("/proc/self/exe").string(); }

// Runs argv with stdout and stderr appended to `log`; returns the wait status.
int RunLogged(const std::vector<std::string>& argv, const fs::path& log, pid_t* started = nullptr) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) throw InputError(argv[0], "", std::string("cannot start: ") + std::strerror(error));
  if (started != nullptr) {
    *started = pid;
    return 0;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

std::string LastLine(const fs::path& log) {
  std::istringstream in(base::ReadWholeFile(log));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const std::string prefix = "viaface: error: ";
  if (last.rfind(prefix, 0) == 0) last = last.substr(prefix.size());
  return last;
}

std::string StatusText(int status) {
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "exit code " + std::to_string(WEXITSTATUS(status));
}

// The source of an item, rendered by a child `viaface say` or `animate` into work/source.mp4
// (with say's side files beside it).
void RenderSourceInto(const synth::BatchItem& item, const fs::path& work, bool sound_only, const RenderArgs& render) {
  fs::create_directories(work);
  const std::string size = sound_only ? "160x120" : std::to_string(item.width) + "x" + std::to_string(item.height);
  std::vector<std::string> argv = {SelfPath(), "--quiet"};
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.17g", item.fps);
  if (item.from_text()) {
    std::string also = "wav,csv,textgrid";
    for (const auto& a : item.also)
      if (!sound_only && a != "csv" && a != "textgrid") also.append(",").append(a);
    argv.insert(argv.end(), {"say", item.text, "--lang", item.lang, "--audio",
                             item.condition == synth::StimulusCondition::kFaceAudio ? "face" : "tts", "--also", also});
    if (!render.codex.empty()) argv.insert(argv.end(), {"--codex", render.codex});
    if (!render.acoustic_model.empty()) argv.insert(argv.end(), {"--acoustic-model", render.acoustic_model});
  } else {
    argv.push_back("animate");
    if (item.from_markers()) argv.insert(argv.end(), {"--markers", item.markers.string()});
    if (item.from_vpt()) argv.insert(argv.end(), {"--viapoints", item.vpt.string()});
    if (!item.audio.empty()) argv.insert(argv.end(), {"--audio", item.audio.string()});
    else argv.push_back("--no-audio");
    if (!item.labels.empty()) argv.insert(argv.end(), {"--labels", item.labels.string()});
  }
  // What say and animate share.
  argv.insert(argv.end(), {"--face", item.face, "--size", size, "--fps", fps, "--head", item.head, "--seed",
                           std::to_string(item.seed), "--preset", sound_only ? "ultrafast" : render.preset});
  if (!item.view.empty()) argv.insert(argv.end(), {"--view", item.view});
  if (!item.background.empty()) argv.insert(argv.end(), {"--background", item.background});
  if (!render.assets.empty()) argv.insert(argv.end(), {"--assets", render.assets});
  argv.insert(argv.end(), {"-o", (work / "source.mp4").string()});
  const fs::path log = work / "log.txt";
  const int status = RunLogged(argv, log);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(item.id, argv[2], LastLine(log) + " (" + StatusText(status) + ")");
}

// What a source's render depends on: the items of a factorial plan share it across conditions
// and SNRs (av, audio and video of a sentence are one render).
std::string SourceKey(const synth::BatchItem& item, bool sound_only, const RenderArgs& render) {
  nlohmann::json j = nlohmann::json::parse(synth::BatchItemParameters(item));
  for (const char* key : {"id", "condition", "audio_from", "snr_db", "noise", "talkers"}) j.erase(key);
  j["face_audio"] = item.condition == synth::StimulusCondition::kFaceAudio;
  j["sound_only"] = sound_only;
  if (sound_only) j.erase("size");
  j["render"] = {render.codex, render.acoustic_model, render.assets, render.preset};
  return base::Sha256Hex(j.dump()).substr(0, 24);
}

// RenderSourceInto, once per source for the whole batch folder: under DIR/.batch/sources/KEY,
// made under a lock (workers of one or many shards may want it at once) and marked complete
// last, so a render cut off by a kill is made again.
synth::RenderedSource RenderSource(const synth::BatchItem& item, bool sound_only, const RenderArgs& render,
                                   const fs::path& batch_dir) {
  const fs::path folder = StateDir(batch_dir) / "sources" / SourceKey(item, sound_only, render);
  fs::create_directories(folder.parent_path());
  const fs::path lock_path = folder.string() + ".lock";
  const int lock = ::open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (lock < 0) throw InputError(lock_path.string(), "", std::string("cannot open: ") + std::strerror(errno));
  while (::flock(lock, LOCK_EX) != 0 && errno == EINTR) {
  }
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }
  } unlock{lock};
  const fs::path complete = folder / "complete";
  if (!fs::exists(complete)) {
    fs::remove_all(folder);
    RenderSourceInto(item, folder, sound_only, render);
    base::WriteFileAtomically(complete, item.id + "\n");
  }
  synth::RenderedSource out;
  out.movie = folder / "source.mp4";
  if (item.from_text()) {
    out.sound = corpus::ReadAudio(folder / "source.wav");
    out.markers = folder / "source.csv";
    out.labels = folder / "source.TextGrid";
    if (!sound_only) {
      for (const auto& a : item.also) out.side_files.push_back(folder / (a == "textgrid" ? "source.TextGrid" : "source." + a));
    }
  } else {
    if (!item.audio.empty()) out.sound = corpus::ReadAudio(item.audio);
    if (item.from_markers()) out.markers = item.markers;
    out.labels = item.labels;
  }
  return out;
}

// --- the worker: one item -------------------------------------------------------------------

// The record of an item that could not be made.
synth::StimulusRecord FailedRecord(const synth::BatchItem& item, const std::string& error) {
  synth::StimulusRecord record;
  record.id = item.id;
  record.row = item.row;
  record.parameters = synth::BatchItemParameters(item);
  record.noise_seed = synth::NoiseSeed(item);
  record.error = error;
  return record;
}

void WriteJsonFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  base::WriteFileAtomically(path, text + "\n");
}

int RunItem(const BatchArgs& args) {
  const auto plan = synth::ReadBatchPlan(args.plan);
  const auto item = std::find_if(plan.begin(), plan.end(), [&](const synth::BatchItem& i) { return i.id == args.id; });
  if (item == plan.end()) throw UsageError("batch item: no id '" + args.id + "' in " + args.plan);
  const fs::path dir = args.output;
  const fs::path work = WorkDir(dir, item->id);
  fs::remove_all(work);
  fs::create_directories(work);
  synth::StimulusRecord record;
  int code = 0;
  try {
    record = synth::MakeStimulus(*item, plan, dir, work, [&](const synth::BatchItem& i, const fs::path&, bool sound_only) {
      return RenderSource(i, sound_only, args.render, dir);
    });
  } catch (const std::exception& e) {
    record = FailedRecord(*item, e.what());
    code = 1;
    std::fprintf(stderr, "viaface: error: %s\n", e.what());
  }
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  WriteJsonFile(StatsPath(dir, item->id),
                nlohmann::json{{"worker_rss_kib", self.ru_maxrss}, {"render_rss_kib", children.ru_maxrss}}.dump());
  WriteJsonFile(RecordPath(dir, item->id), synth::FormatStimulusRecord(record));
  fs::remove_all(work);
  return code;
}

// --- the scheduler --------------------------------------------------------------------------

// An item is done when its record says ok for the same parameters and every file it lists is
// there with the same checksum.
bool AlreadyMade(const fs::path& dir, const synth::BatchItem& item) {
  const fs::path path = RecordPath(dir, item.id);
  if (!fs::is_regular_file(path)) return false;
  synth::StimulusRecord record;
  try {
    record = synth::ParseStimulusRecord(base::ReadWholeFile(path), path.string());
  } catch (const InputError&) {
    return false;
  }
  if (!record.ok || record.parameters != synth::BatchItemParameters(item)) return false;
  for (const auto& f : record.files) {
    const fs::path p = dir / f.path;
    if (!fs::is_regular_file(p) || fs::file_size(p) != f.bytes || base::Sha256OfFile(p) != f.sha256) return false;
  }
  return true;
}

std::string ManifestName(const synth::Shard& shard) {
  if (shard.count == 1) return "manifest.jsonl";
  return "manifest.shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".jsonl";
}

void WriteManifest(const fs::path& path, const std::vector<synth::StimulusRecord>& records) {
  std::string text;
  for (const auto& r : records) text += synth::FormatStimulusRecord(r) + "\n";
  base::WriteFileAtomically(path, text);
}

struct Running {
  synth::BatchItem item;
  std::chrono::steady_clock::time_point start;
};

int RunBatch(const BatchArgs& args, const GlobalOptions& global) {
  const auto start = std::chrono::steady_clock::now();
  if (args.jobs < 1) throw UsageError("--jobs must be at least 1");
  const synth::Shard shard = synth::ParseShard(args.shard);
  const auto plan = synth::ReadBatchPlan(args.plan);  // every row checked before any work
  const auto items = synth::ShardOf(plan, shard);
  const fs::path dir = args.output;
  fs::create_directories(StateDir(dir) / "work");
  // One run per shard of a folder at a time; shards of one plan may share the folder. The lock's
  // descriptor is inherited by the workers on purpose: if only this process is killed, a rerun
  // still refuses to start until its workers have finished their items.
  const fs::path lock_path = StateDir(dir) / ("lock-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count));
  const int lock = ::open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX | LOCK_NB) != 0)
    throw InputError(dir.string(), "", "another batch is running on this folder and shard (" + lock_path.string() + ")");
  for (const auto& item : items) fs::remove_all(WorkDir(dir, item.id));  // what a killed run left

  std::vector<synth::BatchItem> todo;
  int skipped = 0;
  for (const auto& item : items) {
    if (AlreadyMade(dir, item)) ++skipped;
    else todo.push_back(item);
  }
  if (!global.quiet && skipped > 0)
    std::fprintf(stderr, "viaface: %d of %zu items already made with the same parameters and checksums: kept\n", skipped, items.size());

  const std::string self = SelfPath();
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  int done = 0, failed = 0;
  long peak_rss_kib = 0;
  Progress progress("batch", global.quiet);
  bool stop = false;
  while (next < todo.size() || !running.empty()) {
    while (!stop && next < todo.size() && int(running.size()) < args.jobs) {
      const auto& item = todo[next++];
      fs::remove(RecordPath(dir, item.id));
      fs::create_directories(StateDir(dir) / "logs");
      std::vector<std::string> argv = {self, "--quiet", "batch", "item", args.plan, "--id", item.id, "-o", args.output};
      if (!args.render.codex.empty()) argv.insert(argv.end(), {"--codex", args.render.codex});
      if (!args.render.acoustic_model.empty()) argv.insert(argv.end(), {"--acoustic-model", args.render.acoustic_model});
      if (!args.render.assets.empty()) argv.insert(argv.end(), {"--assets", args.render.assets});
      argv.insert(argv.end(), {"--preset", args.render.preset});
      const fs::path log = StateDir(dir) / "logs" / (item.id + ".log");
      fs::remove(log);
      pid_t pid = 0;
      RunLogged(argv, log, &pid);
      running[pid] = {item, std::chrono::steady_clock::now()};
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw InputError("batch", "", std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const synth::BatchItem item = it->second.item;
    running.erase(it);
    ++done;
    const fs::path record_path = RecordPath(dir, item.id);
    bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::is_regular_file(record_path);
    if (!fs::is_regular_file(record_path)) {
      // The worker died before it could say why: record that, with the last line of its log.
      const std::string error = "worker " + StatusText(status) + ": " + LastLine(StateDir(dir) / "logs" / (item.id + ".log"));
      WriteJsonFile(record_path, synth::FormatStimulusRecord(FailedRecord(item, error)));
    }
    if (!ok) {
      ++failed;
      const auto record = synth::ParseStimulusRecord(base::ReadWholeFile(record_path), record_path.string());
      std::fprintf(stderr, "%sviaface: item %s (row %d) failed: %s\n", global.quiet ? "" : "\n", item.id.c_str(), item.row,
                   record.error.c_str());
      if (args.fail_fast) stop = true;
    }
    if (fs::is_regular_file(StatsPath(dir, item.id))) {
      const auto stats = nlohmann::json::parse(base::ReadWholeFile(StatsPath(dir, item.id)));
      peak_rss_kib = std::max({peak_rss_kib, stats.value("worker_rss_kib", 0L), stats.value("render_rss_kib", 0L)});
    }
    progress.Update(done, long(todo.size()), failed ? std::to_string(failed) + " failed" : std::string());
  }
  progress.Done();

  // The manifest: every item of this shard that has a record, in plan order.
  std::set<std::string> made_now;
  for (const auto& item : todo) made_now.insert(item.id);
  std::vector<synth::StimulusRecord> records;
  double seconds_now = 0;
  int made = 0, failures = 0;
  for (const auto& item : items) {
    const fs::path path = RecordPath(dir, item.id);
    if (!fs::is_regular_file(path)) continue;
    records.push_back(synth::ParseStimulusRecord(base::ReadWholeFile(path), path.string()));
    if (!records.back().ok) {
      ++failures;
    } else if (made_now.count(item.id)) {
      ++made, seconds_now += records.back().duration_s;
    }
  }
  WriteManifest(dir / ManifestName(shard), records);
  if (shard.count == 1) base::WriteFileAtomically(dir / "conditions.csv", synth::FormatConditionsCsv(records));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int not_run = int(items.size()) - made - skipped - failures;
  std::printf("batch %s%s: %zu items: %d made now, %d kept, %d failed, %d not run\n", dir.string().c_str(),
              shard.count > 1 ? (" shard " + args.shard).c_str() : "", items.size(), made, skipped, failures, not_run);
  if (made > 0)
    std::printf("  %.1f s of stimulus in %.1f s of wall time: %.2f s of stimulus a second with --jobs %d; "
                "peak memory of a job %.0f MiB\n",
                seconds_now, wall, seconds_now / wall, args.jobs, peak_rss_kib / 1024.0);
  std::printf("manifest: %s\n", (dir / ManifestName(shard)).string().c_str());
  ::close(lock);
  return failures > 0 ? 1 : 0;
}

int MergeManifests(const std::vector<std::string>& dirs, const std::string& output) {
  std::map<int, synth::StimulusRecord> by_row;
  std::map<std::string, std::string> seen;  // id → its record's text
  for (const auto& d : dirs) {
    std::vector<fs::path> manifests;
    for (const auto& entry : fs::directory_iterator(d)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("manifest.shard-", 0) == 0 && entry.path().extension() == ".jsonl") manifests.push_back(entry.path());
    }
    if (manifests.empty()) throw InputError(d, "", "no shard manifests (manifest.shard-I-of-N.jsonl) here");
    std::sort(manifests.begin(), manifests.end());
    for (const auto& m : manifests) {
      std::istringstream in(base::ReadWholeFile(m));
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        if (line.empty()) continue;
        auto record = synth::ParseStimulusRecord(line, m.string() + ": line " + std::to_string(n));
        const std::string text = synth::FormatStimulusRecord(record);
        const auto [it, added] = seen.emplace(record.id, text);
        if (!added && it->second != text)
          throw InputError(m.string(), "line " + std::to_string(n), "item '" + record.id + "' differs from another shard's record of it");
        if (added) by_row[record.row] = std::move(record);
      }
    }
  }
  std::vector<synth::StimulusRecord> records;
  for (auto& [row, r] : by_row) records.push_back(std::move(r));
  const fs::path out = output.empty() ? fs::path(dirs.front()) : fs::path(output);
  fs::create_directories(out);
  WriteManifest(out / "manifest.jsonl", records);
  base::WriteFileAtomically(out / "conditions.csv", synth::FormatConditionsCsv(records));
  std::printf("merged %zu records into %s\n", records.size(), (out / "manifest.jsonl").string().c_str());
  return 0;
}

std::vector<std::string> ReadSentences(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "cannot open the sentence list");
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty() && line[0] != '#') out.push_back(line);
  }
  if (out.empty()) throw InputError(path.string(), "", "no sentences (one a line; '#' starts a comment)");
  return out;
}

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace batch_command

void AddBatchCommand(CLI::App& app, const GlobalOptions& global) {
  using namespace batch_command;
  auto* batch = app.add_subcommand(
      "batch",
      "Stimulus sets from a plan (CSV or JSON Lines, one movie a row: id, text/markers/vpt, face, size, fps, condition, "
      "snr_db, noise, …): every row checked first, then each item made by its own worker; a rerun keeps what is already "
      "made; manifest.jsonl and conditions.csv (PsychoPy) beside the movies.\n"
      "Example: viaface batch plan.csv -o stimuli --jobs 2\n"
      "         parallel viaface batch plan.csv -o stimuli --shard {}/8 ::: 0 1 2 3 4 5 6 7 && viaface batch merge stimuli");
  auto args = std::make_shared<BatchArgs>();
  batch->add_option("plan", args->plan, "The plan: .csv or .jsonl")->check(CLI::ExistingFile);
  batch->add_option("-o,--output", args->output, "Output folder");
  batch->add_option("--jobs", args->jobs, "Items made at once (worker processes)")->capture_default_str();
  batch->add_option("--shard", args->shard, "I/N: make only the items at plan positions ≡ I mod N (for GNU parallel or a Slurm array)")
      ->capture_default_str();
  batch->add_flag("--fail-fast", args->fail_fast, "Stop at the first failing item (default: record it and go on)");
  auto add_render = [&](CLI::App* command) {
    command->add_option("--codex", args->render.codex, "Codex for text items (default: the built-in codex of the language)");
    command->add_option("--acoustic-model", args->render.acoustic_model, "Face-to-acoustics model for face-audio items");
    command->add_option("--assets", args->render.assets, "Third-party data folder (default: $VIAFACE_ASSETS)");
    command->add_option("--preset", args->render.preset, "x264 preset of the movies")->capture_default_str();
  };
  add_render(batch);
  batch->callback([args, &global, batch] {
    if (batch->get_subcommands().empty()) {
      if (args->plan.empty() || args->output.empty()) throw UsageError("batch: give a PLAN and -o DIR (see --help)");
      global.exit_code = RunBatch(*args, global);
    }
  });

  auto* item = batch->add_subcommand("item", "One item of a plan (what batch runs in each worker)");
  item->group("");  // hidden: an implementation detail of batch
  item->add_option("plan", args->plan)->required();
  item->add_option("--id", args->id)->required();
  item->add_option("-o,--output", args->output)->required();
  add_render(item);
  item->callback([args, &global] { global.exit_code = RunItem(*args); });

  auto merge_dirs = std::make_shared<std::vector<std::string>>();
  auto merge_out = std::make_shared<std::string>();
  auto* merge = batch->add_subcommand(
      "merge", "Joins the shard manifests (manifest.shard-I-of-N.jsonl) of one or more batch folders into manifest.jsonl and conditions.csv, in plan order.\n"
               "Example: viaface batch merge stimuli            (shards that shared one folder)");
  merge->add_option("dirs", *merge_dirs, "Batch folders")->required()->check(CLI::ExistingDirectory);
  merge->add_option("-o,--output", *merge_out, "Folder of the merged manifest (default: the first folder)");
  merge->callback([merge_dirs, merge_out, &global] { global.exit_code = MergeManifests(*merge_dirs, *merge_out); });

  auto plan = std::make_shared<synth::FactorialPlanOptions>();
  auto sentences = std::make_shared<std::string>();
  auto conditions = std::make_shared<std::string>("av");
  auto snrs = std::make_shared<std::string>();
  auto faces = std::make_shared<std::string>("auto");
  auto plan_out = std::make_shared<std::string>();
  auto* make_plan = batch->add_subcommand(
      "plan", "A full-factorial plan: every sentence × condition × SNR, faces counterbalanced by a Latin square.\n"
              "Example: viaface batch plan --sentences harvard.txt --conditions av,audio,video --snr -9,-6,-3 -o plan.csv");
  make_plan->add_option("--sentences", *sentences, "Text file, one sentence a line ('#' comments)")->required()->check(CLI::ExistingFile);
  make_plan->add_option("--conditions", *conditions, "Comma-separated: av, audio, video, incongruent, face-audio")->capture_default_str();
  make_plan->add_option("--snr", *snrs, "Comma-separated SNRs in dB (none: clean only; video items are never noisy)");
  make_plan->add_option("--noise", plan->noise, "white, speech-shaped or babble")->capture_default_str();
  make_plan->add_option("--faces", *faces, "Comma-separated faces, counterbalanced")->capture_default_str();
  make_plan->add_option("--lang", plan->lang, "en, ja or auto")->capture_default_str();
  make_plan->add_option("--size", plan->size, "WxH")->capture_default_str();
  make_plan->add_option("--fps", plan->fps, "Frame rate")->capture_default_str();
  make_plan->add_option("--seed", plan->seed, "Seed of every item")->capture_default_str();
  make_plan->add_option("-o,--output", *plan_out, "Plan file (.csv)")->required();
  make_plan->callback([=, &global] {
    plan->sentences = ReadSentences(*sentences);
    plan->conditions = SplitComma(*conditions);
    plan->faces = SplitComma(*faces);
    plan->snrs_db.clear();
    for (const auto& s : SplitComma(*snrs)) {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end != '\0') throw UsageError("--snr '" + s + "' is not a number");
      plan->snrs_db.push_back(v);
    }
    const std::string csv = synth::FormatFactorialPlan(*plan);
    base::WriteFileAtomically(*plan_out, csv);
    if (!global.quiet) {
      const long rows = std::count(csv.begin(), csv.end(), '\n') - 1;
      std::fprintf(stderr, "viaface: wrote %s (%ld items)\n", plan_out->c_str(), rows);
    }
  });
}

}  // namespace viaface::tools
