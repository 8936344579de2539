#include "concurrency/parallel_for.h"
#include "export/coco.h"

#include "export/coco_rle.h"
#include "export/export_files.h"
#include "export/mask_stats.h"
#include "export/overlay.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/object_list.h"

namespace hocap::exporting {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

int handCategory(int side) {
  const auto row = io::hocapClassIndex(side == 0 ? "RIGHT_HAND" : "LEFT_HAND");
  return row ? *row + 1 : 1000 + side;  // the compiled-in list always has both rows
}

Json handCategoryJson(int side) {
  Json names = Json::array(), skeleton = Json::array();
  for (const char* n : kHandJointNames) names.push_back(n);
  for (const auto& [a, b] : kHandBones) skeleton.push_back(Json::array({a + 1, b + 1}));  // COCO's are 1-based
  return Json{{"id", handCategory(side)},
              {"name", side == 0 ? "right_hand" : "left_hand"},
              {"supercategory", "hand"},
              {"keypoints", names},
              {"skeleton", skeleton}};
}

}  // namespace

ExportSummary exportCoco(const ExportInput& in, const fs::path& out, const ExportProgress& progress, int threads) {
  const auto& seq = *in.sequence;
  ExportSummary sum;
  sum.format = "coco";
  sum.out = out;
  const std::size_t K = seq.objects.size();
  const int labelled = static_cast<int>(std::min<std::size_t>(K, 4));  // seg_mask tells objects 1..4 apart
  if (K > 4) sum.warnings.push_back("more than 4 objects: only objects 1..4 have seg_mask pixels, the others get no annotations");

  requireColorImages(in);
  Json categories = Json::array();
  for (int k = 0; k < labelled; ++k)
    categories.push_back(Json{{"id", in.class_inds[static_cast<std::size_t>(k)] + 1},
                              {"name", in.class_names[static_cast<std::size_t>(k)]},
                              {"supercategory", "object"},
                              {"hocap_id", seq.objects[static_cast<std::size_t>(k)].id}});
  categories.push_back(handCategoryJson(0));
  categories.push_back(handCategoryJson(1));
  const std::size_t numCategories = categories.size();

  // Per image (in parallel, kept by index): its image entry and annotations; ids are given
  // afterwards in image order, so they do not depend on the thread count.
  struct ImageResult {
    Json image;  // null: left out
    std::vector<Json> annotations;
    fs::path missingColor;
  };
  auto results = forEachImage<ImageResult>(in, threads, progress, [&](const LabelledImage& im, const io::Camera& cam, ImageResult& r,
                                                                             SharedProgress& shared) {
    shared.step("coco");
    if (!fs::exists(im.color)) {
      r.missingColor = im.color;
      return;
    }
    const auto label = io::readLabelFrame(im.label, cam.height, cam.width);
    const std::string file = "images/" + cam.serial + "/" + io::frameId(im.frame) + ".jpg";
    copyFileAtomic(im.color, out / file);
    r.image = Json{{"id", 0}, {"file_name", file}, {"width", cam.width}, {"height", cam.height}, {"serial", cam.serial}, {"frame", im.frame}};

    const auto stats = labelStats(label.seg_mask);
    const auto annotate = [&](int value, int category) -> Json* {
      const MaskStats& st = stats[static_cast<std::size_t>(value)];
      if (st.empty()) return nullptr;  // nothing visible: no instance (COCO has no empty masks)
      const CocoRle rle = encodeRle(label.seg_mask == value);
      const auto b = st.box();
      r.annotations.push_back(Json{{"id", 0},
                                   {"image_id", 0},
                                   {"category_id", category},
                                   {"segmentation", Json{{"size", Json::array({rle.height, rle.width})}, {"counts", compressRleCounts(rle.counts)}}},
                                   {"area", st.count},
                                   {"bbox", Json::array({b[0], b[1], b[2], b[3]})},
                                   {"iscrowd", 0}});
      return &r.annotations.back();
    };
    for (int k = 0; k < labelled; ++k) annotate(k + 1, static_cast<int>(in.class_inds[static_cast<std::size_t>(k)]) + 1);
    for (int side = 0; side < 2; ++side) {
      Json* a = annotate(5 + side, handCategory(side));
      if (!a) continue;
      Json kp = Json::array();
      int n = 0;
      for (const auto& p : label.hand_joints_2d[static_cast<std::size_t>(side)]) {
        const bool known = p[0] >= 0 && p[1] >= 0 && p[0] < cam.width && p[1] < cam.height;
        const int v = !known ? 0 : label.seg_mask.at<std::uint8_t>(static_cast<int>(p[1]), static_cast<int>(p[0])) == 5 + side ? 2 : 1;
        kp.push_back(known ? p[0] : 0);
        kp.push_back(known ? p[1] : 0);
        kp.push_back(v);
        n += v > 0;
      }
      (*a)["keypoints"] = std::move(kp);
      (*a)["num_keypoints"] = n;
    }
  });

  Json images = Json::array(), annotations = Json::array();
  int imageId = 0, annId = 0;
  std::vector<fs::path> missingColor;
  for (auto& r : results) {
    if (!r.missingColor.empty()) missingColor.push_back(r.missingColor);
    if (r.image.is_null()) continue;
    r.image["id"] = ++imageId;
    images.push_back(std::move(r.image));
    for (auto& a : r.annotations) {
      a["id"] = ++annId;
      a["image_id"] = imageId;
      annotations.push_back(std::move(a));
    }
  }
  sum.images = imageId;
  sum.instances = annId;
  sum.files = imageId;
  if (!missingColor.empty()) sum.warnings.push_back(countedWarning(missingColor, "colour images missing, left out"));
  const Json doc{{"info", Json{{"description", "HO-Cap Studio export of " + seq.folder.string()},
                               {"segmentation", "compressed COCO RLE (pycocotools mask.encode), column-major"},
                               {"keypoint_order", "MediaPipe 21: wrist, thumb, index, middle, ring, little (mcp, pip, dip, tip)"}}},
                 {"licenses", Json::array()},
                 {"images", std::move(images)},
                 {"categories", std::move(categories)},
                 {"annotations", std::move(annotations)}};
  writeJsonAtomic(out / "annotations.json", doc, -1);
  ++sum.files;
  sum.detail = std::to_string(numCategories) + " categories";
  return sum;
}

}  // namespace hocap::exporting
