// Every actor is built in setSetup; showFrame only refills arrays and matrices.
#include "scene_view.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOutlineSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include <QKeyEvent>
#include <QMouseEvent>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <numeric>

#include "io/image_io.h"
#include "problem_guard.h"

namespace hocap::views {
namespace {

constexpr double kFrustumDepth = 0.1;  // metres from the camera centre to the drawn image plane
constexpr double kDefaultViewAngle = 30.0;
constexpr std::array<double, 3> kRealSenseColour{0.95, 0.70, 0.10};
constexpr std::array<double, 3> kHoloLensColour{0.85, 0.20, 0.85};
static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are copied as packed floats");
static_assert(sizeof(std::array<std::uint8_t, 3>) == 3, "colours are copied as packed bytes");

vtkIdType idCount(std::size_t n) { return static_cast<vtkIdType>(n); }

void setMatrix(vtkMatrix4x4* m, const Eigen::Isometry3d& pose) {
  const Eigen::Matrix4d& a = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m->SetElement(r, c, a(r, c));
  m->Modified();
}

// Cells 0..n-1 as single-point vertices: what the point cloud draws.
void setVertexCells(vtkCellArray* cells, vtkIdType n) {
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(n + 1);
  connectivity->SetNumberOfValues(n);
  std::iota(offsets->GetPointer(0), offsets->GetPointer(0) + n + 1, vtkIdType{0});
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, vtkIdType{0});
  cells->SetData(offsets, connectivity);
}

vtkSmartPointer<vtkCellArray> triangleCells(const std::vector<Eigen::Vector3i>& faces) {
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(idCount(faces.size()) + 1);
  connectivity->SetNumberOfValues(3 * idCount(faces.size()));
  for (std::size_t f = 0; f <= faces.size(); ++f) offsets->SetValue(idCount(f), 3 * idCount(f));
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) connectivity->SetValue(3 * idCount(f) + k, faces[f][k]);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, connectivity);
  return cells;
}

void copyPoints(vtkPoints* points, const std::vector<Eigen::Vector3f>& src, vtkIdType n) {
  points->SetNumberOfPoints(n);
  if (n > 0) std::memcpy(points->GetVoidPointer(0), src.data(), static_cast<std::size_t>(n) * sizeof(Eigen::Vector3f));
  points->GetData()->Modified();
  points->Modified();
}

// An RGB vtkImageData from a PNG/JPEG, rows flipped (VTK's images start at the bottom row, as
// OBJ texture coordinates do). Null when the file does not load (listed as a problem: the
// object is drawn in its label colour instead).
vtkSmartPointer<vtkImageData> loadTextureImage(const std::filesystem::path& file) {
  cv::Mat bgr;
  if (!guarded(file.string(), [&] { bgr = io::readColorImage(file); })) return nullptr;
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(bgr.cols, bgr.rows, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<std::uint8_t*>(image->GetScalarPointer());
  for (int r = 0; r < bgr.rows; ++r) {
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(bgr.rows - 1 - r);
    std::uint8_t* row = dst + static_cast<std::ptrdiff_t>(r) * bgr.cols * 3;
    for (int c = 0; c < bgr.cols; ++c) {
      row[3 * c + 0] = src[3 * c + 2];
      row[3 * c + 1] = src[3 * c + 1];
      row[3 * c + 2] = src[3 * c + 0];
    }
  }
  return image;
}

vtkSmartPointer<vtkActor> actorFor(vtkPolyData* data) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

// Surfaces lit by the headlight, with some ambient so faces seen edge-on do not turn black.
void setSurfaceLighting(vtkActor* actor) {
  actor->GetProperty()->SetAmbient(0.25);
  actor->GetProperty()->SetDiffuse(0.8);
}

// Centre and the four image corners at kFrustumDepth, in the camera frame, joined by 8 lines.
vtkSmartPointer<vtkPolyData> frustumLines(const review::SceneCamera& camera) {
  const Eigen::Matrix3d K_inv = camera.K.inverse();
  const double w = camera.width, h = camera.height;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}) {
    const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(u, v, 1.0);
    const Eigen::Vector3d corner = ray * (kFrustumDepth / ray.z());
    points->InsertNextPoint(corner.x(), corner.y(), corner.z());
  }
  vtkNew<vtkCellArray> lines;
  for (vtkIdType k = 1; k <= 4; ++k) {
    lines->InsertNextCell({0, k});
    lines->InsertNextCell({k, k % 4 + 1});
  }
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(points);
  data->SetLines(lines);
  return data;
}

}  // namespace

struct SceneView::Vtk {
  struct CameraProps {
    vtkSmartPointer<vtkActor> frustum;
    vtkSmartPointer<vtkMatrix4x4> world_from_cam;
    vtkSmartPointer<vtkBillboardTextActor3D> label;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // the one drawn now
    double view_angle_deg = kDefaultViewAngle;  // vertical, from K and the image height
    bool hololens = false;
    bool posed = true;
  };
  struct ObjectProps {
    vtkSmartPointer<vtkActor> actor;
    vtkSmartPointer<vtkMatrix4x4> world_from_object;
    bool posed = false;
  };
  struct HandProps {
    vtkSmartPointer<vtkPolyData> mesh;
    vtkSmartPointer<vtkActor> actor;
    vtkIdType vertex_count = 0;  // what the faces index
    bool shown = false;
  };

  vtkNew<vtkPolyData> cloud;
  vtkNew<vtkPoints> cloud_points;
  vtkNew<vtkUnsignedCharArray> cloud_rgb;
  vtkNew<vtkCellArray> cloud_vertices;
  vtkIdType cloud_vertex_count = 0;
  vtkSmartPointer<vtkActor> cloud_actor;

  vtkNew<vtkOutlineSource> table_box;
  vtkNew<vtkActor> table_actor;
  vtkNew<vtkAxesActor> axes;
  geometry::AlignedBox table = geometry::hocapWorkVolume();

  std::vector<CameraProps> cameras;
  std::vector<ObjectProps> objects;
  std::array<HandProps, 2> hands;
  std::array<bool, 5> layer_on{true, true, true, true, true};
  vtkSmartPointer<vtkActor> markers;  // keypoints being picked, on one object

  bool layerOn(Layer layer) const { return layer_on[static_cast<std::size_t>(layer)]; }
  std::vector<vtkProp*> setupProps() const;
  void buildCameras(const std::vector<review::SceneCamera>& rig);
  void buildObjects(const std::vector<review::SceneObject>& list);
  void buildHands(const review::SceneSetup& setup);
  void placeCamera(CameraProps& camera, const Eigen::Isometry3d& pose);

};


std::vector<vtkProp*> SceneView::Vtk::setupProps() const {
  std::vector<vtkProp*> props;
  for (const auto& c : cameras) props.insert(props.end(), {c.frustum.Get(), c.label.Get()});
  for (const auto& o : objects) props.push_back(o.actor);
  for (const auto& h : hands)
    if (h.actor) props.push_back(h.actor);
  if (markers) props.push_back(markers);
  return props;
}

void SceneView::Vtk::placeCamera(CameraProps& camera, const Eigen::Isometry3d& pose) {
  camera.pose = pose;
  setMatrix(camera.world_from_cam, pose);
  camera.frustum->Modified();
  // The label floats just above the camera centre (world Z is up).
  const Eigen::Vector3d at = pose.translation() + Eigen::Vector3d(0, 0, 0.03);
  camera.label->SetPosition(at.x(), at.y(), at.z());
}

void SceneView::Vtk::buildCameras(const std::vector<review::SceneCamera>& rig) {
  for (const auto& camera : rig) {
    CameraProps props;
    props.hololens = camera.hololens;
    if (camera.height > 0 && camera.K(1, 1) > 0)
      props.view_angle_deg = 2.0 * std::atan(0.5 * camera.height / camera.K(1, 1)) * 180.0 / std::numbers::pi;
    props.frustum = actorFor(frustumLines(camera));
    props.world_from_cam = vtkSmartPointer<vtkMatrix4x4>::New();
    props.frustum->SetUserMatrix(props.world_from_cam);
    const auto& colour = camera.hololens ? kHoloLensColour : kRealSenseColour;
    props.frustum->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
    props.frustum->GetProperty()->SetLighting(false);
    props.frustum->GetProperty()->SetLineWidth(camera.hololens ? 3.0f : 2.0f);
    props.label = vtkSmartPointer<vtkBillboardTextActor3D>::New();
    props.label->SetInput(camera.serial.c_str());
    props.label->GetTextProperty()->SetFontSize(14);
    props.label->GetTextProperty()->SetColor(0.15, 0.15, 0.2);
    props.label->GetTextProperty()->SetJustificationToCentered();
    placeCamera(props, camera.world_from_cam);
    props.posed = camera.posed;  // a camera without extrinsics is not drawn at the origin
    cameras.push_back(std::move(props));
  }
}

void SceneView::Vtk::buildObjects(const std::vector<review::SceneObject>& list) {
  for (const auto& object : list) {
    const auto& mesh = object.mesh;
    vtkNew<vtkPoints> points;
    copyPoints(points, mesh.vertices, idCount(mesh.vertices.size()));
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetPolys(triangleCells(mesh.faces));
    if (mesh.normals.size() == mesh.vertices.size() && !mesh.normals.empty()) {
      vtkNew<vtkFloatArray> normals;
      normals->SetNumberOfComponents(3);
      normals->SetNumberOfTuples(idCount(mesh.normals.size()));
      std::memcpy(normals->GetPointer(0), mesh.normals.data(), mesh.normals.size() * sizeof(Eigen::Vector3f));
      data->GetPointData()->SetNormals(normals);
    }
    ObjectProps props;
    props.actor = actorFor(data);
    setSurfaceLighting(props.actor);
    props.world_from_object = vtkSmartPointer<vtkMatrix4x4>::New();
    props.actor->SetUserMatrix(props.world_from_object);
    vtkSmartPointer<vtkImageData> image;
    if (mesh.uvs.size() == mesh.vertices.size() && !mesh.uvs.empty() && !mesh.texture.empty())
      image = loadTextureImage(mesh.texture);
    if (image) {
      vtkNew<vtkFloatArray> uvs;
      uvs->SetNumberOfComponents(2);
      uvs->SetNumberOfTuples(idCount(mesh.uvs.size()));
      for (std::size_t i = 0; i < mesh.uvs.size(); ++i) uvs->SetTypedTuple(idCount(i), mesh.uvs[i].data());
      data->GetPointData()->SetTCoords(uvs);
      vtkNew<vtkTexture> texture;
      texture->SetInputData(image);
      texture->InterpolateOn();
      props.actor->SetTexture(texture);
      props.actor->GetProperty()->SetColor(1, 1, 1);
    } else {
      props.actor->GetProperty()->SetColor(object.rgb[0] / 255.0, object.rgb[1] / 255.0, object.rgb[2] / 255.0);
    }
    objects.push_back(std::move(props));
  }
}

void SceneView::Vtk::buildHands(const review::SceneSetup& setup) {
  for (std::size_t side = 0; side < 2; ++side) {
    HandProps& hand = hands[side];
    hand = {};
    const auto& faces = setup.hand_faces[side];
    if (faces.empty()) continue;
    int max_index = 0, min_index = 0;
    for (const auto& f : faces) max_index = std::max(max_index, f.maxCoeff()), min_index = std::min(min_index, f.minCoeff());
    // MANO has 778 vertices: faces naming millions (or a negative one) would size the points
    // from the file. The hand is not drawn, and the Problems dock says so.
    constexpr int kMaxHandVertices = 100000;
    if (min_index < 0 || max_index >= kMaxHandVertices) {
      ProblemReporter::instance().report({side == 0 ? "MANO_RIGHT.pkl" : "MANO_LEFT.pkl",
                                          "the hand's faces name vertex " + std::to_string(min_index < 0 ? min_index : max_index) +
                                              " (MANO has 778): the hand is not drawn",
                                          -1});
      continue;
    }
    hand.vertex_count = max_index + 1;
    vtkNew<vtkPoints> points;
    points->SetNumberOfPoints(hand.vertex_count);
    std::fill_n(static_cast<float*>(points->GetVoidPointer(0)), 3 * hand.vertex_count, 0.0f);
    hand.mesh = vtkSmartPointer<vtkPolyData>::New();
    hand.mesh->SetPoints(points);
    hand.mesh->SetPolys(triangleCells(faces));
    hand.actor = actorFor(hand.mesh);
    setSurfaceLighting(hand.actor);
    const auto& rgb = setup.hand_rgb[side];
    hand.actor->GetProperty()->SetColor(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
  }
}

SceneView::SceneView(QWidget* parent) : VtkWidget(parent), vtk_(std::make_unique<Vtk>()) {
  setMinimumSize(160, 120);
  auto& v = *vtk_;
  vtkRenderer* renderer = this->renderer();
  // Light grey-blue gradient, lighter at the bottom.
  renderer->GradientBackgroundOn();
  renderer->SetBackground(0.86, 0.89, 0.93);
  renderer->SetBackground2(0.62, 0.70, 0.80);

  v.cloud_rgb->SetNumberOfComponents(3);
  v.cloud_rgb->SetName("rgb");
  v.cloud->SetPoints(v.cloud_points);
  v.cloud->SetVerts(v.cloud_vertices);
  v.cloud->GetPointData()->SetScalars(v.cloud_rgb);
  v.cloud_actor = actorFor(v.cloud);
  v.cloud_actor->GetProperty()->SetPointSize(2.0f);
  v.cloud_actor->GetProperty()->SetLighting(false);
  renderer->AddActor(v.cloud_actor);

  vtkNew<vtkPolyDataMapper> table_mapper;
  table_mapper->SetInputConnection(v.table_box->GetOutputPort());
  v.table_actor->SetMapper(table_mapper);
  v.table_actor->GetProperty()->SetColor(0.30, 0.32, 0.38);
  v.table_actor->GetProperty()->SetLighting(false);
  v.table_actor->GetProperty()->SetLineWidth(1.5f);
  renderer->AddActor(v.table_actor);

  v.axes->SetTotalLength(0.1, 0.1, 0.1);
  v.axes->AxisLabelsOff();
  renderer->AddActor(v.axes);

  setSetup(review::SceneSetup{});
}

// The base releases the renderer's graphics, these actors' included, in its own destructor.
SceneView::~SceneView() = default;

void SceneView::rendered() {
  if (!frame_pending_) return;
  frame_pending_ = false;
  ++rendered_frames_;
  emit frameRendered(shown_frame_);
}

void SceneView::setSetup(const review::SceneSetup& setup) {
  auto& v = *vtk_;
  for (vtkProp* prop : v.setupProps()) {
    releaseProp(prop);
    renderer()->RemoveViewProp(prop);
  }
  v.cameras.clear();
  v.objects.clear();
  v.markers = nullptr;

  v.table = setup.table;
  v.table_box->SetBounds(setup.table.min.x(), setup.table.max.x(), setup.table.min.y(), setup.table.max.y(),
                         setup.table.min.z(), setup.table.max.z());
  v.buildCameras(setup.cameras);
  v.buildObjects(setup.objects);
  v.buildHands(setup);
  for (vtkProp* prop : v.setupProps()) renderer()->AddViewProp(prop);

  copyPoints(v.cloud_points, {}, 0);
  v.cloud_rgb->SetNumberOfTuples(0);
  setVertexCells(v.cloud_vertices, 0);
  v.cloud_vertex_count = 0;
  v.cloud->Modified();
  shown_frame_ = -1;
  frame_pending_ = false;
  updateVisibility();
  resetView();
}

void SceneView::showFrame(const review::SceneFrame& frame) {
  auto& v = *vtk_;
  const vtkIdType n = idCount(frame.points.size());
  copyPoints(v.cloud_points, frame.points, n);
  v.cloud_rgb->SetNumberOfTuples(n);
  auto* rgb = v.cloud_rgb->GetPointer(0);
  if (frame.rgb.size() == frame.points.size()) {
    if (n > 0) std::memcpy(rgb, frame.rgb.data(), 3 * static_cast<std::size_t>(n));
  } else {
    std::fill_n(rgb, 3 * n, std::uint8_t{160});  // no colours given: grey
  }
  v.cloud_rgb->Modified();
  if (n != v.cloud_vertex_count) {
    setVertexCells(v.cloud_vertices, n);
    v.cloud_vertex_count = n;
  }
  v.cloud->Modified();

  for (std::size_t i = 0; i < v.objects.size(); ++i) {
    auto& object = v.objects[i];
    const bool has_pose = i < frame.world_from_object.size() && frame.world_from_object[i].has_value();
    object.posed = has_pose;
    if (has_pose) {
      setMatrix(object.world_from_object, *frame.world_from_object[i]);
      object.actor->Modified();
    }
  }

  for (std::size_t side = 0; side < 2; ++side) {
    auto& hand = v.hands[side];
    const auto& vertices = frame.hand_vertices[side];
    hand.shown = hand.mesh && idCount(vertices.size()) >= hand.vertex_count;
    if (hand.shown) {
      copyPoints(hand.mesh->GetPoints(), vertices, hand.vertex_count);
      hand.mesh->Modified();
    }
  }

  for (auto& camera : v.cameras) {
    if (!camera.hololens) continue;
    camera.posed = frame.world_from_hololens.has_value();
    if (camera.posed) v.placeCamera(camera, *frame.world_from_hololens);
  }

  shown_frame_ = frame.frame;
  frame_pending_ = true;
  updateVisibility();
  update();
}

void SceneView::updateVisibility() {
  auto& v = *vtk_;
  v.cloud_actor->SetVisibility(v.layerOn(Layer::Points));
  v.table_actor->SetVisibility(v.layerOn(Layer::Table));
  v.axes->SetVisibility(v.layerOn(Layer::Table));
  for (auto& object : v.objects) object.actor->SetVisibility(v.layerOn(Layer::Objects) && object.posed);
  for (auto& hand : v.hands)
    if (hand.actor) hand.actor->SetVisibility(v.layerOn(Layer::Hands) && hand.shown);
  for (auto& camera : v.cameras) {
    const bool on = v.layerOn(Layer::Cameras) && camera.posed;
    camera.frustum->SetVisibility(on);
    camera.label->SetVisibility(on);
  }
}

void SceneView::setLayerVisible(Layer layer, bool on) {
  vtk_->layer_on[static_cast<std::size_t>(layer)] = on;
  updateVisibility();
  update();
}

void SceneView::resetView() {
  auto& v = *vtk_;
  const Eigen::Vector3d centre = 0.5 * (v.table.min + v.table.max);
  const double extent = std::max((v.table.max - v.table.min).norm(), 0.1);
  const Eigen::Vector3d eye = centre + extent * Eigen::Vector3d(0.0, -1.3, 1.0);  // front is -Y, Z is up
  vtkCamera* camera = renderer()->GetActiveCamera();
  camera->SetWindowCenter(0, 0);
  camera->SetViewAngle(kDefaultViewAngle);
  camera->SetFocalPoint(centre.data());
  camera->SetPosition(eye.data());
  camera->SetViewUp(0, 0, 1);
  camera->OrthogonalizeViewUp();
  renderer()->ResetCameraClippingRange();
  update();
}

void SceneView::lookThroughCamera(int index) {
  auto& v = *vtk_;
  if (index < 0 || index >= static_cast<int>(v.cameras.size())) return;
  const auto& props = v.cameras[static_cast<std::size_t>(index)];
  if (!props.posed) return;
  // The drawn pose (the HoloLens moves), the intrinsics of the setup.
  const Eigen::Isometry3d& pose = props.pose;
  const Eigen::Vector3d eye = pose.translation();
  const Eigen::Vector3d forward = pose.linear().col(2);  // OpenCV: z forward, y down
  const Eigen::Vector3d up = -pose.linear().col(1);
  const Eigen::Vector3d focal = eye + forward;
  vtkCamera* camera = renderer()->GetActiveCamera();
  camera->SetPosition(eye.data());
  camera->SetFocalPoint(focal.data());
  camera->SetViewUp(up.data());
  camera->SetWindowCenter(0, 0);
  camera->SetViewAngle(props.view_angle_deg);
  renderer()->ResetCameraClippingRange();
  update();
}

Eigen::Vector3d SceneView::cameraPosition() const {
  const double* p = renderer()->GetActiveCamera()->GetPosition();
  return {p[0], p[1], p[2]};
}

void SceneView::setPicking(bool on) {
  picking_ = on;
  setCursor(on ? Qt::CrossCursor : Qt::ArrowCursor);
}

std::optional<std::pair<int, Eigen::Vector3d>> SceneView::pickObject(QPointF at) {
  std::vector<PickTarget> targets;
  std::vector<int> index;  // of each target in the setup's objects
  for (std::size_t k = 0; k < vtk_->objects.size(); ++k) {
    const auto& o = vtk_->objects[k];
    if (!o.posed || !o.actor->GetVisibility()) continue;
    targets.push_back({o.actor, o.world_from_object});
    index.push_back(static_cast<int>(k));
  }
  auto hit = pickSurface(renderer(), targets, displayPoint(at));
  if (hit) hit->first = index[static_cast<std::size_t>(hit->first)];
  return hit;
}

void SceneView::setObjectMarkers(int object, const std::vector<Eigen::Vector3d>& points) {
  auto& v = *vtk_;
  if (v.markers) {
    releaseProp(v.markers);
    renderer()->RemoveActor(v.markers);
  }
  v.markers = nullptr;
  if (object >= 0 && object < static_cast<int>(v.objects.size()) && !points.empty()) {
    vtkNew<vtkPolyData> poly;
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> verts;
    for (const auto& p : points) {
      const vtkIdType id = pts->InsertNextPoint(p.x(), p.y(), p.z());
      verts->InsertNextCell(1, &id);
    }
    poly->SetPoints(pts);
    poly->SetVerts(verts);
    v.markers = actorFor(poly);
    v.markers->GetProperty()->SetColor(1.0, 0.2, 0.2);
    v.markers->GetProperty()->SetPointSize(14);
    v.markers->GetProperty()->SetRenderPointsAsSpheres(true);
    v.markers->SetUserMatrix(v.objects[static_cast<std::size_t>(object)].world_from_object);  // moves with the object
    renderer()->AddActor(v.markers);
  }
  update();
}

void SceneView::mousePressEvent(QMouseEvent* event) {
  if (picking_ && event->button() == Qt::LeftButton) click_.press(event->position());
  VtkWidget::mousePressEvent(event);  // a drag from here turns the view
}

void SceneView::mouseReleaseEvent(QMouseEvent* event) {
  const bool click = event->button() == Qt::LeftButton && click_.releaseIsClick(event->position());
  VtkWidget::mouseReleaseEvent(event);
  // A click that did not drag: a pick (the press went to VTK too, which turned nothing).
  if (picking_ && click)
    if (const auto hit = pickObject(event->position())) emit objectPicked(hit->first, hit->second);
}

// 'r' is ours: back to the default view. Every other key goes on to VTK's style.
void SceneView::keyPressEvent(QKeyEvent* event) {
  if (event->key() == Qt::Key_R && !(event->modifiers() & (Qt::ControlModifier | Qt::AltModifier))) {
    resetView();
    event->accept();
    return;
  }
  VtkWidget::keyPressEvent(event);
}

}  // namespace hocap::views
