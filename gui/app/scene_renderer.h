// The 3-D views of the supervision GUI (docs/gui.md), drawn with VTK into
// an offscreen render window and handed to the Qt window as an RGB image:
//  - the arm view, in {G} (metres): the Meca500's links along its
//    Denavit-Hartenberg chain, the handpiece from the flange to the file
//    frame, the file, and the canal placed at the tooth's estimated pose;
//  - the canal view, in {P} (millimetres): the canal's surface (the
//    preoperative model's, or a mesh of dentibot-canal), its central path,
//    and the file inside it, placed by T_P_F from the telemetry.
// Debian 12's VTK Qt module is built against Qt 5, so the views are
// rendered offscreen (the path dentibot-canal's --render uses) rather than
// into a Qt 6 OpenGL widget.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "dentibot/gui/scene.h"

class vtkActor;
class vtkPoints;
class vtkPolyData;
class vtkRenderWindow;
class vtkRenderer;
class vtkTransform;

namespace dentibot::gui {

// A rectangle of the rendered image, in pixels from its top-left corner.
struct PixelBox {
  bool valid = false;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive
};

// The colours the views draw with (RGB, 0-1); the headless checks look for
// them in the screenshots.
struct SceneColours {
  static constexpr std::array<double, 3> kCanal{0.45, 0.75, 0.95};
  static constexpr std::array<double, 3> kFile{0.95, 0.72, 0.10};
  static constexpr std::array<double, 3> kBackground{0.16, 0.16, 0.18};
};

class SceneRenderer {
 public:
  enum View : int { kArmView = 0, kCanalView = 1 };

  SceneRenderer();
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The geometry, and the canal's surface: a mesh in {P} in millimetres
  // (nullptr: built from the canal model; no canal model either: none).
  void setGeometry(const SceneGeometry& geometry, vtkSmartPointer<vtkPolyData> canal_mesh_mm);
  bool hasCanalSurface() const { return canal_surface_ != nullptr; }
  // Places everything for one record's pose.
  void show(const ScenePose& pose);
  void resize(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  // Renders; rgb holds width*height*3 bytes, rows from the top.
  void render(std::vector<std::uint8_t>& rgb);

  // The view under a pixel (from the top-left).
  View viewAt(int x, int y) const;
  void orbit(View view, double azimuth_deg, double elevation_deg);
  void zoom(View view, double factor);
  void resetCameras();

  // Where the canal's surface and the file are drawn in the canal view, in
  // the last rendered image (pixels from its top-left corner).
  PixelBox canalBox() const;
  PixelBox fileBox() const;

 private:
  PixelBox project(vtkRenderer* renderer, const std::vector<std::array<double, 3>>& points) const;
  void updateArm(const ScenePose& pose);

  SceneGeometry geometry_;
  int width_ = 1000, height_ = 700;
  vtkSmartPointer<vtkRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> arm_view_, canal_view_;
  // Arm view.
  vtkSmartPointer<vtkPoints> arm_points_;
  vtkSmartPointer<vtkPolyData> arm_line_;
  vtkSmartPointer<vtkPoints> handpiece_points_, file_points_G_;
  vtkSmartPointer<vtkActor> tooth_in_G_;
  vtkSmartPointer<vtkTransform> T_G_P_mm_;
  // Canal view.
  vtkSmartPointer<vtkPolyData> canal_surface_;
  vtkSmartPointer<vtkActor> canal_actor_, canal_path_actor_, file_actor_P_, shank_actor_P_;
  vtkSmartPointer<vtkPoints> file_points_P_, shank_points_P_;
  bool tooth_known_ = false;
  std::array<std::array<double, 3>, 2> file_P_mm_{};  // top of the flutes, tip
};

// Reads a surface mesh (.stl, .vtp, .vtk legacy PolyData): nullptr with `why`.
vtkSmartPointer<vtkPolyData> readCanalMesh(const std::string& path, std::string& why);

}  // namespace dentibot::gui
