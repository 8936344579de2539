num_frames: 30
object_ids: [G01_1, G02_4]
mano_sides: [right]
task_id: 1
subject_id: subject_1
realsense:
  serials: ['../../etc', '043422252387']
  width: 640
  height: 480
hololens:
  serial: hololens_kv5h72
  pv_width: 1280
  pv_height: 720
extrinsics: extrinsics_20231014.yaml
