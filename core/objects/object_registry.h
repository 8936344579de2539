#pragma once
// The object registry: every object HO-Cap Studio knows, in one SQLite file shared by all
// windows and processes of the user (WAL journal, so readers never wait for a writer). Keyed by
// object id because names repeat (HO-Cap has several "blue_spatula"-like names across ids).
// Seeded with HO-Cap's 64 objects on first open. One ObjectRegistry is one connection: use it
// from one thread at a time, and open another for another thread.
#include <Eigen/Core>
#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "objects/object_symmetry.h"

struct sqlite3;

namespace hocap::objects {

struct ObjectRecord {
  std::string id;    // G01_1, or the user's own
  std::string name;  // fruit_snacks; not unique
  // Relative to a dataset root (HO-Cap's models/<id>/...) or absolute (user-added).
  std::filesystem::path textured_mesh;
  std::filesystem::path cleaned_mesh;
  std::vector<int> keypoint_vertices;  // vertex ids of cleaned_mesh, for validation labels
  Symmetry symmetry;
  double units_scale = 1.0;  // file coordinates times this = metres (0.001 for a mesh in mm)
  std::string created;       // ISO 8601 UTC with milliseconds, set by the registry
  std::string modified;
  bool operator==(const ObjectRecord&) const = default;
};

// A mesh path of a record as a file: absolute paths as they are, relative ones under `datasetRoot`.
std::filesystem::path resolveMeshPath(const std::filesystem::path& mesh, const std::filesystem::path& datasetRoot);

// Any failure of the registry file; the message starts with the file's path.
class RegistryError : public std::runtime_error {
 public:
  RegistryError(std::filesystem::path file, const std::string& what)
      : std::runtime_error(file.string() + ": " + what), file_(std::move(file)) {}
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

// The file stayed locked by another writer for the whole busy timeout.
class RegistryBusy : public RegistryError {
 public:
  using RegistryError::RegistryError;
};

class ObjectRegistry {
 public:
  // 1: objects; 2: the validation label sets (eval/label_store.h) in the same file.
  static constexpr int kSchemaVersion = 2;
  static constexpr std::chrono::milliseconds kDefaultBusyTimeout{5000};

  // $HOCAP_REGISTRY, else $XDG_DATA_HOME/hocap-studio/objects.sqlite, else
  // ~/.local/share/hocap-studio/objects.sqlite.
  static std::filesystem::path defaultPath();

  // Opens or creates `file` (and its folder), migrates the schema, seeds a new file. Throws
  // RegistryError for a corrupt or non-SQLite file or one of a newer schema, RegistryBusy.
  explicit ObjectRegistry(std::filesystem::path file, std::chrono::milliseconds busyTimeout = kDefaultBusyTimeout);
  ~ObjectRegistry();
  ObjectRegistry(const ObjectRegistry&) = delete;
  ObjectRegistry& operator=(const ObjectRegistry&) = delete;
  ObjectRegistry(ObjectRegistry&& other) noexcept;
  ObjectRegistry& operator=(ObjectRegistry&& other) noexcept;

  const std::filesystem::path& file() const { return file_; }

  // The open connection, for the label sets kept in the same file (eval::LabelStore).
  sqlite3* connection() const { return db_; }

  // Registry order: HO-Cap's objects in hocap-objects.tsv order, then the others as added.
  std::vector<ObjectRecord> all() const;
  std::optional<ObjectRecord> find(const std::string& id) const;
  // Objects whose id or name contains `text`, ignoring ASCII case; all for an empty text.
  std::vector<ObjectRecord> search(const std::string& text) const;
  int count() const;
  bool contains(const std::string& id) const { return find(id).has_value(); }

  // Sets created and modified; returns the stored record. Throws RegistryError if the id exists
  // or is empty, or the scale is not positive.
  ObjectRecord add(ObjectRecord record);
  // Replaces every field but created; sets modified. Throws RegistryError for an unknown id.
  ObjectRecord update(ObjectRecord record);
  // False when there was no such id.
  bool remove(const std::string& id);

 private:
  void open(std::chrono::milliseconds busyTimeout);
  void migrate();
  void close() noexcept;

  std::filesystem::path file_;
  sqlite3* db_ = nullptr;
};

// The registered symmetry of each of `ids` (none for an id the registry does not have), from
// `file`, or defaultPath() when empty: what pose fusion and the evaluation compare poses up to.
// A registry file that does not exist yet is not created (a batch run must leave nothing in
// the user's data folder) and gives none for all; an unreadable one throws RegistryError.
std::map<std::string, Symmetry> registeredSymmetries(const std::vector<std::string>& ids, std::filesystem::path file = {});
// The records of those of `ids` the registry has, on the same terms (the keypoint vertices the
// validation labels are placed on come from here too).
std::map<std::string, ObjectRecord> registeredRecords(const std::vector<std::string>& ids, std::filesystem::path file = {});

}  // namespace hocap::objects
