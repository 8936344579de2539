#include "pipeline/stage_table.h"

#include "io/layout_paths.h"
#include "pipeline/stages.h"

namespace hocap::pipeline {

const std::vector<StageInfo>& stageTable() {
  // name, folder, record folder, in chunks, in all, factory
  namespace p = io::paths;
  static const std::vector<StageInfo> table{
      {stage::kSegment, p::kSegmentationFolder, p::kSegmentationFolder, false, true, makeSegmentImportStage},
      {stage::kHandDetect, p::kHandDetectionFolder, p::kHandDetectionFolder, false, true, makeHandDetectImportStage},
      {stage::kHandTriangulate, p::kHandDetectionFolder, p::kTriangulationRecordFolder, false, true, makeHandTriangulateStage},
      {stage::kObjectInit, p::kFdPoseSolverFolder, p::kFdPoseSolverFolder, true, true, makeObjectInitStage},
      {stage::kObjectTrack, p::kObjectPoseSolverFolder, p::kObjectPoseSolverFolder, true, true, makeObjectTrackStage},
      {stage::kHandCalibrate, p::kHandPoseSolverFolder, p::kCalibrationRecordFolder, false, false, makeHandCalibrateStage},
      {stage::kHandFit, p::kHandPoseSolverFolder, p::kHandPoseSolverFolder, false, true, makeHandFitStage},
      {stage::kJoint, p::kJointPoseSolverFolder, p::kJointPoseSolverFolder, false, true, makeJointStage},
      {stage::kHololens, p::kHoloPoseSolverFolder, p::kHoloPoseSolverFolder, false, true, makeHololensStage},
      {stage::kLabels, p::kLabelsFolder, p::kLabelsFolder, false, true, makeLabelsStage},
  };
  return table;
}

const StageInfo* stageInfo(std::string_view name) {
  for (const auto& s : stageTable())
    if (s.name == name) return &s;
  return nullptr;
}

std::string stageNamesText() {
  std::string out;
  for (const auto& s : stageTable()) out += (out.empty() ? "" : ", ") + std::string(s.name);
  return out;
}

}  // namespace hocap::pipeline
