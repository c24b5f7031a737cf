#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/version.hpp>
#include <kinoatlas/benchmark/benchmark_database.hpp>

#include "ompl_properties.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace kinoatlas {

namespace {

// The SQLite application id of kinoatlas' databases: "kaDB".
constexpr std::uint32_t kApplicationId = 0x6B614442;

// OMPL's schema (ompl_benchmark_statistics.py); runs and progress get a
// column per property.
constexpr const char* kSchema = R"(
CREATE TABLE experiments
  (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL, timelimit REAL,
   memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,
   date DATETIME, seed INTEGER, setup TEXT);
CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE runs
  (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
   FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
   FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress
  (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
   FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
)";

// The views OMPL's script adds: per experiment, and overall, each planner's
// best configuration by success rate, then mean time.
constexpr const char* kViews = R"(
CREATE VIEW bestPlannerConfigsPerExperiment AS
  SELECT plannerid, experimentid, MIN(avg_solved) AS avg_solved, avg_total_time FROM
    (SELECT plannerid, plannerName, experimentid, AVG(solved) AS avg_solved, AVG(total_time) AS avg_total_time FROM
      (SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, solved, time AS total_time
       FROM plannerConfigs INNER JOIN experiments INNER JOIN runs
       ON plannerConfigs.id = runs.plannerid AND experiments.id = runs.experimentid)
     GROUP BY plannerid, experimentid)
  GROUP BY plannerName, experimentid ORDER BY avg_solved DESC, avg_total_time ASC;
CREATE VIEW bestPlannerConfigs AS
  SELECT plannerid, MIN(avg_solved) AS avg_solved, avg_total_time FROM
    (SELECT plannerid, plannerName, AVG(solved) AS avg_solved, AVG(total_time) AS avg_total_time FROM
      (SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, solved, time AS total_time
       FROM plannerConfigs INNER JOIN experiments INNER JOIN runs
       ON plannerConfigs.id = runs.plannerid AND experiments.id = runs.experimentid)
     GROUP BY plannerid)
  GROUP BY plannerName ORDER BY avg_solved DESC, avg_total_time ASC;
)";

struct CloseDatabase {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct FinalizeStatement {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Database = std::unique_ptr<sqlite3, CloseDatabase>;
using Statement = std::unique_ptr<sqlite3_stmt, FinalizeStatement>;

// SQLite failing on a database of our own making is a bug, not bad input.
void require_ok(sqlite3* db, int code, const char* what) {
  if (code != SQLITE_OK && code != SQLITE_DONE && code != SQLITE_ROW)
    throw std::runtime_error(fmt::format("SQLite: {}: {}", what, sqlite3_errmsg(db)));
}

void execute(sqlite3* db, const std::string& sql) {
  require_ok(db, sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), sql.c_str());
}

Statement prepare(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  require_ok(db, sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), sql.c_str());
  return Statement(s);
}

void bind_value(sqlite3_stmt* s, int at, const detail::PropertyValue& value) {
  if (const auto* d = std::get_if<double>(&value))
    sqlite3_bind_double(s, at, *d);
  else if (const auto* n = std::get_if<std::int64_t>(&value))
    sqlite3_bind_int64(s, at, *n);
  else
    sqlite3_bind_null(s, at);
}
void bind_text(sqlite3_stmt* s, int at, const std::string& text) {
  sqlite3_bind_text(s, at, text.c_str(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
}

// Runs the statement once, then makes it ready for the next values.
sqlite3_int64 step(sqlite3* db, sqlite3_stmt* s) {
  require_ok(db, sqlite3_step(s), sqlite3_sql(s));
  sqlite3_reset(s);
  sqlite3_clear_bindings(s);
  return sqlite3_last_insert_rowid(db);
}

void add_property_columns(sqlite3* db) {
  for (const auto& p : detail::run_properties())
    execute(db, fmt::format("ALTER TABLE runs ADD {} {}", detail::column_name(p.name), p.type));
  for (const auto& p : detail::progress_properties())
    if (std::string(p.name) != "time")  // in the table already
      execute(db, fmt::format("ALTER TABLE progress ADD {} {}", detail::column_name(p.name), p.type));
}

void insert_enums(sqlite3* db) {
  const Statement s = prepare(db, "INSERT INTO enums VALUES (?, ?, ?)");
  for (std::size_t i = 0; i < detail::kOmplStatusNames.size(); ++i) {
    bind_text(s.get(), 1, "status");
    sqlite3_bind_int64(s.get(), 2, static_cast<sqlite3_int64>(i));
    bind_text(s.get(), 3, detail::kOmplStatusNames[i]);
    step(db, s.get());
  }
}

sqlite3_int64 insert_experiment(sqlite3* db, const BenchmarkRecord& record, const BenchmarkExperiment& e) {
  const Statement s = prepare(db, "INSERT INTO experiments VALUES (NULL, ?, ?, ?, 0, ?, ?, ?, '', ?, ?, ?)");
  bind_text(s.get(), 1, detail::experiment_name(e));
  sqlite3_bind_double(s.get(), 2, record.total_time_s);
  sqlite3_bind_double(s.get(), 3, e.time_limit_s);
  sqlite3_bind_int64(s.get(), 4, static_cast<sqlite3_int64>(record.grid.seeds.size()));
  bind_text(s.get(), 5, fmt::format("kinoatlas {}", library_version()));
  bind_text(s.get(), 6, record.host);
  bind_text(s.get(), 7, record.started);
  sqlite3_bind_int64(s.get(), 8, record.grid.seeds.empty() ? 0 : static_cast<sqlite3_int64>(record.grid.seeds.front()));
  bind_text(s.get(), 9, detail::experiment_setup(record, e));
  return step(db, s.get());
}

// The planner's configuration: one row per (name, settings), as OMPL's
// script finds or adds it.
sqlite3_int64 planner_config(sqlite3* db, const std::string& name, const std::string& settings) {
  const Statement find = prepare(db, "SELECT id FROM plannerConfigs WHERE name = ? AND settings = ?");
  bind_text(find.get(), 1, name);
  bind_text(find.get(), 2, settings);
  if (sqlite3_step(find.get()) == SQLITE_ROW) return sqlite3_column_int64(find.get(), 0);
  const Statement add = prepare(db, "INSERT INTO plannerConfigs VALUES (NULL, ?, ?)");
  bind_text(add.get(), 1, name);
  bind_text(add.get(), 2, settings);
  return step(db, add.get());
}

// INSERT (OR IGNORE: OMPL's script skips repeated progress times) INTO table.
std::string insert_sql(const char* table, const std::vector<std::string>& columns, bool or_ignore = false) {
  std::string names, marks;
  for (const std::string& c : columns) {
    names += (names.empty() ? "" : ", ") + c;
    marks += marks.empty() ? "?" : ", ?";
  }
  return fmt::format("INSERT {}INTO {} ({}) VALUES ({})", or_ignore ? "OR IGNORE " : "", table, names, marks);
}

void insert_runs(sqlite3* db, sqlite3_int64 experiment, sqlite3_int64 planner, const std::vector<BenchmarkRun>& runs) {
  std::vector<std::string> columns = {"experimentid", "plannerid"}, progress_columns = {"runid"};
  for (const auto& p : detail::run_properties()) columns.push_back(detail::column_name(p.name));
  for (const auto& p : detail::progress_properties()) progress_columns.push_back(detail::column_name(p.name));
  const Statement run = prepare(db, insert_sql("runs", columns));
  const Statement progress = prepare(db, insert_sql("progress", progress_columns, true));
  for (const BenchmarkRun& r : runs) {
    sqlite3_bind_int64(run.get(), 1, experiment);
    sqlite3_bind_int64(run.get(), 2, planner);
    int at = 3;
    for (const auto& p : detail::run_properties()) bind_value(run.get(), at++, p.value(r));
    const sqlite3_int64 id = step(db, run.get());
    for (const GrowthPoint& g : r.stats.growth) {
      sqlite3_bind_int64(progress.get(), 1, id);
      at = 2;
      for (const auto& p : detail::progress_properties()) bind_value(progress.get(), at++, p.value(g));
      step(db, progress.get());
    }
  }
}

std::string serialise(sqlite3* db) {
  sqlite3_int64 size = 0;
  unsigned char* bytes = sqlite3_serialize(db, "main", &size, 0);
  if (!bytes) throw std::bad_alloc();
  std::string out(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(size));
  sqlite3_free(bytes);
  return out;
}

}  // namespace

void require_replaceable_database(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return;  // nothing there, or a device the write refuses
  // The header: 16 bytes of magic, the application id big-endian at offset 68.
  std::ifstream in(path, std::ios::binary);
  char header[72] = {};
  in.read(header, sizeof header);
  const auto byte = [&](int i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(header[i])); };
  const std::uint32_t id = byte(68) << 24 | byte(69) << 16 | byte(70) << 8 | byte(71);
  if (in.gcount() < 72 || std::memcmp(header, "SQLite format 3", 16) != 0 || id != kApplicationId)
    throw InputError(path, 0, "", "exists and is not a kinoatlas benchmark database: not replaced (remove it first)");
}

std::string benchmark_database(const BenchmarkRecord& record) {
  sqlite3* raw = nullptr;
  const int opened = sqlite3_open(":memory:", &raw);
  const Database db(raw);
  require_ok(raw, opened, "open");
  execute(raw, fmt::format("PRAGMA application_id = {}; PRAGMA foreign_keys = ON; BEGIN", kApplicationId));
  execute(raw, kSchema);
  add_property_columns(raw);
  insert_enums(raw);
  for (const BenchmarkExperiment& e : record.experiments) {
    const sqlite3_int64 experiment = insert_experiment(raw, record, e);
    std::string settings;
    for (const std::string& line : detail::common_properties(e)) settings += line + '\n' + ';';
    for (const auto& [name, runs] : e.planners) insert_runs(raw, experiment, planner_config(raw, name, settings), runs);
  }
  execute(raw, kViews);
  execute(raw, "COMMIT");
  return serialise(raw);
}

}  // namespace kinoatlas
