#include "scene_renderer.h"

#include <algorithm>
#include <cmath>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCleanPolyData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataReader.h>
#include <vtkPolyLine.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSTLReader.h>
#include <vtkSphereSource.h>
#include <vtkTransform.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkCylinderSource.h>

#include "vtk_polyline.h"

namespace dentibot::gui {

namespace {

using control::Vec3;

void setColour(vtkActor* a, const std::array<double, 3>& c) { a->GetProperty()->SetColor(c[0], c[1], c[2]); }

// A tube along a polyline of n points whose coordinates are set per frame;
// coincident points (zero-length links of the DH chain) are merged first.
struct Tube {
  vtkSmartPointer<vtkPoints> points;
  vtkSmartPointer<vtkActor> actor;
};

Tube makeTube(int n, double radius, const std::array<double, 3>& colour, vtkSmartPointer<vtkPolyData>* line_out = nullptr) {
  Tube t;
  t.points = vtkSmartPointer<vtkPoints>::New();
  t.points->SetNumberOfPoints(n);
  for (int i = 0; i < n; ++i) t.points->SetPoint(i, 0.0, 0.0, static_cast<double>(i));
  vtkNew<vtkPolyLine> line;
  line->GetPointIds()->SetNumberOfIds(n);
  for (int i = 0; i < n; ++i) line->GetPointIds()->SetId(i, i);
  vtkNew<vtkCellArray> cells;
  cells->InsertNextCell(line);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(t.points);
  poly->SetLines(cells);
  vtkNew<vtkCleanPolyData> clean;
  clean->SetInputData(poly);
  clean->SetTolerance(0.0);
  clean->PointMergingOn();
  vtkNew<vtkTubeFilter> tube;
  tube->SetInputConnection(clean->GetOutputPort());
  tube->SetRadius(radius);
  tube->SetNumberOfSides(20);
  tube->CappingOn();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(tube->GetOutputPort());
  t.actor = vtkSmartPointer<vtkActor>::New();
  t.actor->SetMapper(mapper);
  setColour(t.actor, colour);
  if (line_out != nullptr) *line_out = poly;
  return t;
}

void setPoint(vtkPoints* p, int i, const Vec3& v, double scale = 1.0) {
  p->SetPoint(i, v.x() * scale, v.y() * scale, v.z() * scale);
}

void touch(vtkPoints* p) {
  p->Modified();
}

// The canal's surface from its preoperative model: rings of the model's
// radius about the central path, every 0.1 mm of depth, in {P} (mm).
vtkSmartPointer<vtkPolyData> canalSurfaceOfModel(const control::CanalModel& canal) {
  const double apex = canal.apexDepth();
  const int stations = std::max(2, static_cast<int>(std::ceil(apex / 1e-4)) + 1);
  constexpr int kSides = 40;
  vtkNew<vtkPoints> points;
  for (int k = 0; k < stations; ++k) {
    const double z = apex * k / (stations - 1);
    const Vec3 c = canal.centre(z), t = canal.tangent(z);
    Vec3 u = t.cross(Vec3::UnitX());
    if (u.norm() < 1e-6) u = t.cross(Vec3::UnitY());
    u.normalize();
    const Vec3 v = t.cross(u);
    const double r = canal.radiusAtDepth(z);
    for (int s = 0; s < kSides; ++s) {
      const double a = 2.0 * control::kPi * s / kSides;
      const Vec3 p = c + r * (std::cos(a) * u + std::sin(a) * v);
      points->InsertNextPoint(p.x() * 1e3, p.y() * 1e3, p.z() * 1e3);
    }
  }
  vtkNew<vtkCellArray> strips;
  for (int k = 0; k + 1 < stations; ++k) {
    strips->InsertNextCell(2 * (kSides + 1));
    for (int s = 0; s <= kSides; ++s) {
      strips->InsertCellPoint(k * kSides + s % kSides);
      strips->InsertCellPoint((k + 1) * kSides + s % kSides);
    }
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetStrips(strips);
  return poly;
}

vtkSmartPointer<vtkPolyData> canalPathOfModel(const control::CanalModel& canal) {
  const double apex = canal.apexDepth();
  constexpr int kStations = 200;
  return tools::polyLine(kStations, [&](int k) {
    const Vec3 c = canal.centre(apex * k / (kStations - 1)) * 1e3;
    return std::array<double, 3>{c.x(), c.y(), c.z()};
  });
}

bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

}  // namespace

vtkSmartPointer<vtkPolyData> readCanalMesh(const std::string& path, std::string& why) {
  vtkSmartPointer<vtkPolyData> out;
  if (endsWith(path, ".stl")) {
    vtkNew<vtkSTLReader> r;
    r->SetFileName(path.c_str());
    r->Update();
    out = r->GetOutput();
  } else if (endsWith(path, ".vtp")) {
    vtkNew<vtkXMLPolyDataReader> r;
    r->SetFileName(path.c_str());
    r->Update();
    out = r->GetOutput();
  } else if (endsWith(path, ".vtk")) {
    vtkNew<vtkPolyDataReader> r;
    r->SetFileName(path.c_str());
    r->Update();
    out = r->GetOutput();
  } else {
    why = path + ": a canal mesh is .stl, .vtp (VTK XML PolyData) or .vtk (legacy PolyData), in {P} in mm";
    return nullptr;
  }
  if (out == nullptr || out->GetNumberOfCells() == 0) {
    why = path + ": no surface could be read from it";
    return nullptr;
  }
  return out;
}

SceneRenderer::SceneRenderer() {
  window_ = vtkSmartPointer<vtkRenderWindow>::New();
  window_->SetOffScreenRendering(1);
  window_->SetMultiSamples(4);
  window_->SetSize(width_, height_);
  arm_view_ = vtkSmartPointer<vtkRenderer>::New();
  canal_view_ = vtkSmartPointer<vtkRenderer>::New();
  arm_view_->SetViewport(0.0, 0.0, 0.5, 1.0);
  canal_view_->SetViewport(0.5, 0.0, 1.0, 1.0);
  const auto& bg = SceneColours::kBackground;
  arm_view_->SetBackground(bg[0], bg[1], bg[2]);
  canal_view_->SetBackground(bg[0] * 0.8, bg[1] * 0.8, bg[2] * 0.8);
  window_->AddRenderer(arm_view_);
  window_->AddRenderer(canal_view_);

  // The arm: its chain's origins joined, a base, the handpiece, the file.
  Tube arm = makeTube(control::kArmJoints + 1, 0.020, {0.78, 0.79, 0.82}, &arm_line_);
  arm_points_ = arm.points;
  arm_view_->AddActor(arm.actor);
  vtkNew<vtkCylinderSource> base;
  base->SetRadius(0.075);
  base->SetHeight(0.02);
  base->SetResolution(40);
  vtkNew<vtkPolyDataMapper> base_mapper;
  base_mapper->SetInputConnection(base->GetOutputPort());
  vtkNew<vtkActor> base_actor;
  base_actor->SetMapper(base_mapper);
  base_actor->RotateX(90.0);  // the cylinder's axis from y to z
  base_actor->SetPosition(0.0, 0.0, -0.01);
  setColour(base_actor, {0.45, 0.46, 0.5});
  arm_view_->AddActor(base_actor);
  Tube handpiece = makeTube(2, 0.011, {0.35, 0.55, 0.75});
  handpiece_points_ = handpiece.points;
  arm_view_->AddActor(handpiece.actor);
  Tube file_G = makeTube(2, 0.0025, SceneColours::kFile);
  file_points_G_ = file_G.points;
  arm_view_->AddActor(file_G.actor);

  // The canal view's file: the fluted part and the shank above it.
  Tube file_P = makeTube(2, 0.15, SceneColours::kFile);
  file_points_P_ = file_P.points;
  file_actor_P_ = file_P.actor;
  Tube shank = makeTube(2, 0.5, {0.70, 0.71, 0.74});
  shank_points_P_ = shank.points;
  shank_actor_P_ = shank.actor;
  canal_view_->AddActor(file_actor_P_);
  canal_view_->AddActor(shank_actor_P_);
  T_G_P_mm_ = vtkSmartPointer<vtkTransform>::New();
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::setGeometry(const SceneGeometry& geometry, vtkSmartPointer<vtkPolyData> canal_mesh_mm) {
  geometry_ = geometry;
  if (canal_actor_ != nullptr) canal_view_->RemoveActor(canal_actor_);
  if (canal_path_actor_ != nullptr) canal_view_->RemoveActor(canal_path_actor_);
  if (tooth_in_G_ != nullptr) arm_view_->RemoveActor(tooth_in_G_);
  canal_actor_ = canal_path_actor_ = tooth_in_G_ = nullptr;
  canal_surface_ = canal_mesh_mm != nullptr ? canal_mesh_mm
                   : geometry.has_canal    ? canalSurfaceOfModel(geometry.canal)
                                           : nullptr;
  if (canal_surface_ != nullptr) {
    vtkNew<vtkPolyDataMapper> m;
    m->SetInputData(canal_surface_);
    canal_actor_ = vtkSmartPointer<vtkActor>::New();
    canal_actor_->SetMapper(m);
    setColour(canal_actor_, SceneColours::kCanal);
    canal_actor_->GetProperty()->SetOpacity(0.35);
    canal_actor_->GetProperty()->BackfaceCullingOn();
    canal_view_->AddActor(canal_actor_);
    tooth_in_G_ = vtkSmartPointer<vtkActor>::New();
    tooth_in_G_->SetMapper(m);
    setColour(tooth_in_G_, SceneColours::kCanal);
    tooth_in_G_->SetUserTransform(T_G_P_mm_);
    tooth_in_G_->VisibilityOff();
    arm_view_->AddActor(tooth_in_G_);
  }
  if (geometry.has_canal) {
    vtkNew<vtkPolyDataMapper> m;
    m->SetInputData(canalPathOfModel(geometry.canal));
    canal_path_actor_ = vtkSmartPointer<vtkActor>::New();
    canal_path_actor_->SetMapper(m);
    setColour(canal_path_actor_, {0.15, 0.35, 0.85});
    canal_path_actor_->GetProperty()->SetLineWidth(2.0);
    canal_view_->AddActor(canal_path_actor_);
  }
}

void SceneRenderer::updateArm(const ScenePose& pose) {
  for (int i = 0; i <= control::kArmJoints; ++i) setPoint(arm_points_, i, pose.T_G_frames[static_cast<std::size_t>(i)].t);
  touch(arm_points_);
  arm_line_->Modified();
  setPoint(handpiece_points_, 0, pose.T_G_frames[control::kArmJoints].t);
  setPoint(handpiece_points_, 1, pose.T_G_F.t);
  touch(handpiece_points_);
  setPoint(file_points_G_, 0, pose.T_G_F.t);
  setPoint(file_points_G_, 1, pose.tip_G);
  touch(file_points_G_);
}

void SceneRenderer::show(const ScenePose& pose) {
  updateArm(pose);
  tooth_known_ = pose.tooth_known;
  file_actor_P_->SetVisibility(pose.tooth_known);
  shank_actor_P_->SetVisibility(pose.tooth_known);
  if (tooth_in_G_ != nullptr) tooth_in_G_->SetVisibility(pose.tooth_known);
  if (!pose.tooth_known) return;
  // The canal view: the file in {P}, mm.
  const Vec3 top = pose.T_P_F.t * 1e3, tip = pose.tip_P * 1e3;
  const Vec3 up = pose.T_P_F.apply(Vec3(0.0, 0.0, -0.012)) * 1e3;  // 12 mm of shank above the flutes
  file_P_mm_ = {{{top.x(), top.y(), top.z()}, {tip.x(), tip.y(), tip.z()}}};
  setPoint(file_points_P_, 0, top);
  setPoint(file_points_P_, 1, tip);
  touch(file_points_P_);
  setPoint(shank_points_P_, 0, up);
  setPoint(shank_points_P_, 1, top);
  touch(shank_points_P_);
  // The tooth in the arm view, where the controller estimates it.
  double m[16];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[r * 4 + c] = pose.T_G_P.R(r, c) * 1e-3;
    m[r * 4 + 3] = pose.T_G_P.t[r];
  }
  m[12] = m[13] = m[14] = 0.0;
  m[15] = 1.0;
  T_G_P_mm_->SetMatrix(m);
}

void SceneRenderer::resize(int width, int height) {
  width_ = std::max(width, 64);
  height_ = std::max(height, 64);
  window_->SetSize(width_, height_);
}

void SceneRenderer::resetCameras() {
  // The arm from the front left, a little above, the whole arm in view.
  vtkCamera* a = arm_view_->GetActiveCamera();
  a->SetFocalPoint(0.15, 0.0, 0.2);
  a->SetPosition(0.15 + 0.62, -0.75, 0.2 + 0.35);
  a->SetViewUp(0.0, 0.0, 1.0);
  arm_view_->ResetCamera(-0.08, 0.42, -0.2, 0.2, -0.02, 0.42);
  a->Zoom(1.5);
  // The canal from its side, the apex down (z_P runs into the tooth), the
  // file's shank above the entrance in view.
  vtkCamera* c = canal_view_->GetActiveCamera();
  double b[6] = {-3.0, 3.0, -3.0, 3.0, -12.0, 25.0};
  if (canal_surface_ != nullptr) {
    canal_surface_->GetBounds(b);
    b[4] = std::min(b[4], -12.0);
  }
  const double cx = 0.5 * (b[0] + b[1]), cy = 0.5 * (b[2] + b[3]), cz = 0.5 * (b[4] + b[5]);
  c->SetFocalPoint(cx, cy, cz);
  c->SetPosition(cx, cy - 100.0, cz);
  c->SetViewUp(0.0, 0.0, -1.0);
  canal_view_->ResetCamera(b);
  c->Zoom(1.15);
}

SceneRenderer::View SceneRenderer::viewAt(int x, int /*y*/) const {
  return x < width_ / 2 ? kArmView : kCanalView;
}

void SceneRenderer::orbit(View view, double azimuth_deg, double elevation_deg) {
  vtkRenderer* r = view == kArmView ? arm_view_.Get() : canal_view_.Get();
  vtkCamera* c = r->GetActiveCamera();
  c->Azimuth(azimuth_deg);
  c->Elevation(elevation_deg);
  c->OrthogonalizeViewUp();
  r->ResetCameraClippingRange();
}

void SceneRenderer::zoom(View view, double factor) {
  vtkRenderer* r = view == kArmView ? arm_view_.Get() : canal_view_.Get();
  r->GetActiveCamera()->Dolly(factor);
  r->ResetCameraClippingRange();
}

void SceneRenderer::render(std::vector<std::uint8_t>& rgb) {
  arm_view_->ResetCameraClippingRange();
  canal_view_->ResetCameraClippingRange();
  window_->Render();
  vtkNew<vtkUnsignedCharArray> pixels;
  window_->GetPixelData(0, 0, width_ - 1, height_ - 1, 0, pixels);
  rgb.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3);
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  const std::uint8_t* src = pixels->GetPointer(0);
  for (int y = 0; y < height_; ++y) {  // VTK's rows run from the bottom
    std::copy(src + static_cast<std::size_t>(height_ - 1 - y) * row, src + static_cast<std::size_t>(height_ - y) * row,
              rgb.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * row));
  }
}

PixelBox SceneRenderer::project(vtkRenderer* renderer, const std::vector<std::array<double, 3>>& points) const {
  PixelBox b;
  for (const auto& p : points) {
    renderer->SetWorldPoint(p[0], p[1], p[2], 1.0);
    renderer->WorldToDisplay();
    const double* d = renderer->GetDisplayPoint();
    const int x = static_cast<int>(std::lround(d[0]));
    const int y = height_ - 1 - static_cast<int>(std::lround(d[1]));
    if (!b.valid) {
      b = PixelBox{true, x, y, x, y};
    } else {
      b.x0 = std::min(b.x0, x);
      b.x1 = std::max(b.x1, x);
      b.y0 = std::min(b.y0, y);
      b.y1 = std::max(b.y1, y);
    }
  }
  // Clipped to the view.
  if (b.valid) {
    const int vx0 = width_ / 2, vx1 = width_ - 1;
    b.x0 = std::clamp(b.x0, vx0, vx1);
    b.x1 = std::clamp(b.x1, vx0, vx1);
    b.y0 = std::clamp(b.y0, 0, height_ - 1);
    b.y1 = std::clamp(b.y1, 0, height_ - 1);
  }
  return b;
}

PixelBox SceneRenderer::canalBox() const {
  if (canal_surface_ == nullptr) return {};
  std::vector<std::array<double, 3>> pts;
  const vtkIdType n = canal_surface_->GetNumberOfPoints();
  const vtkIdType step = std::max<vtkIdType>(1, n / 4000);
  for (vtkIdType i = 0; i < n; i += step) {
    double p[3];
    canal_surface_->GetPoint(i, p);
    pts.push_back({p[0], p[1], p[2]});
  }
  return project(canal_view_, pts);
}

PixelBox SceneRenderer::fileBox() const {
  if (!tooth_known_) return {};
  return project(canal_view_, {file_P_mm_[0], file_P_mm_[1]});
}

}  // namespace dentibot::gui
