#pragma once
// Where the stages read object masks from (the contracts): processed/segmentation/sam2/ when
// it exists (imported, or a SAM2 worker's), else processed/segmentation/studio/ (the built-in
// segmenter's); both hold <serial>/mask/mask_XXXXXX.png with value = object index + 1.
#include <filesystem>

#include "pipeline/stage.h"

namespace hocap::pipeline {

std::filesystem::path segmentationDir(const StageContext& ctx);

// The built-in segmentation of `segment` (detect::PromptSegmenter from the prompts in
// processed/studio/prompts.json), written to processed/segmentation/studio/.
StageReport runBuiltinSegmentation(const StageContext& ctx);

}  // namespace hocap::pipeline
