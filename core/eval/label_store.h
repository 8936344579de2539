#pragma once
// Validation label sets (the paper hand-labels 800 random RealSense images): the images drawn
// at random across the views and frames of one or many recordings, seeded and stratified so
// that every recording and view is represented, and each annotator's clicks on them, kept in
// the object registry's SQLite file (one file per user, shared by all windows and processes).
// A set exports to and imports from the `hocap eval --labels` JSON (reference_2d.h), one
// recording at a time; two annotators' labels of the same images give their agreement.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "objects/object_registry.h"

namespace hocap::eval {

struct LabelImage {
  int index = 0;             // in the set, 0..n-1, the labelling order
  std::string sequence;      // the recording's folder, absolute
  std::string serial;        // a RealSense view
  int frame = 0;
  bool operator==(const LabelImage&) const = default;
};

// What a click labels: "<object id>/<keypoint k>", "right/<joint j>" or "left/<joint j>"
// (MediaPipe joint order, as everywhere).
std::string objectTarget(const std::string& objectId, int keypoint);
std::string handTarget(int side, int joint);
// Not a point: stored (without one) when an annotator finishes an image, with the seconds the
// image took; an imported file finishes the images it places a point on.
inline constexpr const char* kImageFinished = "image/finished";

struct Label {
  std::string target;
  std::optional<Eigen::Vector2d> uv;  // nothing: "not visible"
  double seconds = 0;                 // time spent on the image when it was placed
};

// Draws `count` images: the (recording, view) cells share the count evenly (the remainder to
// cells chosen by the seed), each cell's frames drawn without replacement; then shuffled, so
// that labelling in order never dwells on one view. Deterministic for a seed.
std::vector<LabelImage> sampleLabelImages(const std::vector<const io::Sequence*>& sequences, int count, std::uint64_t seed);

struct LabelSetInfo {
  std::string name;
  std::uint64_t seed = 0;
  int images = 0;
  int labelled_images = 0;  // images with at least one label by anyone
  std::vector<std::string> annotators;
  std::string created;
};

struct Agreement {
  int common_targets = 0;      // labelled visible by both
  double mean_px = 0;          // mean distance between their clicks
  double max_px = 0;
  int visibility_disagreements = 0;  // one said visible, the other not
};

class LabelStore {
 public:
  // Uses `registry`'s open connection; one store per registry object, one thread at a time.
  explicit LabelStore(objects::ObjectRegistry& registry) : registry_(registry) {}

  // Throws objects::RegistryError if the name is taken or empty.
  void createSet(const std::string& name, std::uint64_t seed, const std::vector<LabelImage>& images);
  std::vector<LabelSetInfo> sets() const;
  std::vector<LabelImage> images(const std::string& set) const;  // throws RegistryError for an unknown set

  // Replaces the annotator's label of that target on that image.
  void setLabel(const std::string& set, int image, const std::string& annotator, const Label& label);
  // Several labels of one image in one transaction.
  void setLabels(const std::string& set, int image, const std::string& annotator, const std::vector<Label>& labels);
  void clearLabel(const std::string& set, int image, const std::string& annotator, const std::string& target);
  // The annotator's points and "not visible"s on that image (not the finished mark).
  std::vector<Label> labels(const std::string& set, int image, const std::string& annotator) const;

  // The `--labels` JSON of the set's images of `seq` by `annotator`: every image of that
  // recording, its labelled targets as [u, v], the others null; with "object_keypoints" (object
  // frame, m; objectKeypoints[k] for object k) so that the file says what was labelled.
  nlohmann::json exportJson(const std::string& set, const io::Sequence& seq, const std::string& annotator,
                            const std::vector<std::vector<Eigen::Vector3d>>& objectKeypoints) const;
  // The reverse: the file's points become the annotator's labels of the set's images of `seq`
  // with the same serial and frame; returns how many labels were stored. Throws io::FormatError
  // naming the file for a malformed file or an image that is not in the set.
  int importJson(const std::string& set, const io::Sequence& seq, const std::string& annotator, const std::filesystem::path& file);

  // Whether any set holds a label of one of the object's keypoints: they are stored by index, so
  // picking the keypoints again changes what those labels mean.
  bool hasLabelsOf(const std::string& objectId) const;
  // The images `annotator` finished (index -> seconds spent on it).
  std::map<int, double> finishedImages(const std::string& set, const std::string& annotator) const;

  Agreement agreement(const std::string& set, const std::string& a, const std::string& b) const;

 private:
  objects::ObjectRegistry& registry_;
};

}  // namespace hocap::eval
