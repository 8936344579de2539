#pragma once
// The stage implementations that exist so far, each in its own file.
#include <memory>

#include "pipeline/stage.h"
#include "pipeline/stage_names.h"

namespace hocap::pipeline {

std::unique_ptr<Stage> makeSegmentImportStage();
std::unique_ptr<Stage> makeHandDetectImportStage();
std::unique_ptr<Stage> makeHandTriangulateStage();
std::unique_ptr<Stage> makeObjectInitStage();
std::unique_ptr<Stage> makeHandFitStage();
std::unique_ptr<Stage> makeHandCalibrateStage();
std::unique_ptr<Stage> makeObjectTrackStage();
std::unique_ptr<Stage> makeJointStage();
std::unique_ptr<Stage> makeHololensStage();
std::unique_ptr<Stage> makeLabelsStage();

// hand-detect's live path (MediaPipe on every RealSense image), when it does not import.
StageReport runLiveHandDetection(const StageContext& ctx);

}  // namespace hocap::pipeline
