#pragma once
// Every file and folder name of the on-disk layout that the code composes (hocap-format.md,
// architecture.md), in one place: a recording's own files, the stages' folders under
// processed/, and Studio's files. Relative to the recording folder unless said otherwise; a
// name written again elsewhere is refused by tests/check_layout_paths.sh.
namespace hocap::io::paths {

// Beside the recordings, under the dataset root.
inline constexpr const char* kCalibration = "calibration";

// In a recording's folder.
inline constexpr const char* kProcessed = "processed";
inline constexpr const char* kGroundTruth = "ground_truth";
inline constexpr const char* kPosesO = "poses_o.npy";  // objects, K x N x 7 (also a stage's output name)
inline constexpr const char* kPosesM = "poses_m.npy";  // hands, 2 x N x 51
inline constexpr const char* kPosesPv = "poses_pv.npy";  // the HoloLens, N x 7
inline constexpr const char* kPosesMKeypoints = "poses_m_kpt.npy";  // hand-fit's keypoint pass
inline constexpr const char* kPvRawPoses = "holo_pv_poses_raw.npy";
inline constexpr const char* kFdPosesMerged = "fd_poses_merged_raw.npy";

// What every stage run leaves in its record folder (pipeline/runner.h).
inline constexpr const char* kRunRecord = "run.json";
inline constexpr const char* kQualityRecord = "quality.json";
inline constexpr const char* kLastFailureRecord = "last_failure.json";

// The stages' folders, under processed/.
inline constexpr const char* kSegmentationFolder = "segmentation";
inline constexpr const char* kHandDetectionFolder = "hand_detection";
inline constexpr const char* kFdPoseSolverFolder = "fd_pose_solver";
inline constexpr const char* kObjectPoseSolverFolder = "object_pose_solver";
inline constexpr const char* kHandPoseSolverFolder = "hand_pose_solver";
inline constexpr const char* kJointPoseSolverFolder = "joint_pose_solver";
inline constexpr const char* kHoloPoseSolverFolder = "holo_pose_solver";
inline constexpr const char* kLabelsFolder = "labels";
inline constexpr const char* kTriangulationRecordFolder = "hand_detection/triangulation";  // hand-triangulate's run.json
inline constexpr const char* kCalibrationRecordFolder = "hand_pose_solver/calibration";   // hand-calibrate's
inline constexpr const char* kJobsFolder = "jobs";      // hocap submit's plans
inline constexpr const char* kImportFolder = "import";  // hocap import-bag's resume state

// The stages' results, from the recording folder.
inline constexpr const char* kSam2Masks = "processed/segmentation/sam2";
inline constexpr const char* kStudioMasks = "processed/segmentation/studio";
inline constexpr const char* kInitMasks = "processed/segmentation/init";
inline constexpr const char* kHandmarksFile = "processed/hand_detection/mp_handmarks_results.npz";
inline constexpr const char* kRawJointsFile = "processed/hand_detection/mp_joints_3d_raw.npy";
inline constexpr const char* kTriangulatedJointsFile = "processed/hand_detection/mp_joints_3d_interpolated.npy";
inline constexpr const char* kFdPoseSolver = "processed/fd_pose_solver";
inline constexpr const char* kFdMergedPoses = "processed/fd_pose_solver/fd_poses_merged_raw.npy";
inline constexpr const char* kObjectTrackPoses = "processed/object_pose_solver/poses_o.npy";
inline constexpr const char* kHandFitPoses = "processed/hand_pose_solver/poses_m.npy";
inline constexpr const char* kHandFitKeypointPoses = "processed/hand_pose_solver/poses_m_kpt.npy";
inline constexpr const char* kHandFitJoints = "processed/hand_pose_solver/joints_3d.npy";
inline constexpr const char* kHandFitKeypointJoints = "processed/hand_pose_solver/joints_3d_kpt.npy";
inline constexpr const char* kJointObjectPoses = "processed/joint_pose_solver/poses_o.npy";
inline constexpr const char* kJointHandPoses = "processed/joint_pose_solver/poses_m.npy";
inline constexpr const char* kRefinedPvPoses = "processed/holo_pose_solver/poses_pv.npy";

// Studio's own files.
inline constexpr const char* kStudioFolder = "processed/studio";
inline constexpr const char* kPromptsFile = "processed/studio/prompts.json";
inline constexpr const char* kConstraintsFile = "processed/studio/constraints.json";
inline constexpr const char* kSessionFile = "processed/studio/session.json";
inline constexpr const char* kHistoryFolder = "processed/studio/history";

// The synthetic recordings' truth.
inline constexpr const char* kTruthMasks = "ground_truth/masks";
inline constexpr const char* kTruthPosesO = "ground_truth/poses_o.npy";
inline constexpr const char* kTruthPosesM = "ground_truth/poses_m.npy";
inline constexpr const char* kTruthPosesPv = "ground_truth/poses_pv.npy";
inline constexpr const char* kTruthJoints = "ground_truth/hand_joints_3d.npy";
inline constexpr const char* kTruthFile = "ground_truth/synth.json";

}  // namespace hocap::io::paths
