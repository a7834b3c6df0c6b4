// What a person looks at: the overlay picture (ITK's PNG writer), the
// canal's surface (VTK: marching cubes, smoothing, STL / PolyData writers)
// and its offscreen render with the centre line.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include <itkImageFileWriter.h>
#include <itkRGBPixel.h>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkPolyDataWriter.h>
#include <vtkPolyLine.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <vtkWindowedSincPolyDataFilter.h>
#include <vtkXMLPolyDataWriter.h>

#include "canal_pipeline.h"
#include "vtk_polyline.h"

namespace dentibot::canal {

namespace {

void refuseExisting(const std::string& path) {
  struct stat st{};
  if (::lstat(path.c_str(), &st) == 0) throw OutputError(path + ": exists; an output is never written over");
}

bool endsWith(const std::string& s, const char* ext) {
  const std::size_t n = std::char_traits<char>::length(ext);
  return s.size() >= n && s.compare(s.size() - n, n, ext) == 0;
}

double polyValue(const std::array<double, 7>& c, double z) {
  double v = 0.0;
  for (double a : c) v = v * z + a;
  return v;
}

struct Rgb {
  unsigned char r, g, b;
};

// The oriented volume's grey value at (i, j, k) as a display level 0-1.
struct Display {
  const Volume* v;
  double air, dentin;
  double level(long i, long j, long k) const {
    const auto size = v->GetBufferedRegion().GetSize();
    const double x = v->GetBufferPointer()[(static_cast<std::size_t>(k) * size[1] + static_cast<std::size_t>(j)) * size[0] + static_cast<std::size_t>(i)];
    return std::clamp((x - air) / (dentin - air), 0.0, 1.2) / 1.2;
  }
};

}  // namespace

void writeOverlayPng(const CanalExtraction& e, const std::string& path) {
  refuseExisting(path);
  const Volume* v = e.oriented.GetPointer();
  const auto size = v->GetBufferedRegion().GetSize();
  const auto sp = v->GetSpacing();
  const auto org = v->GetOrigin();
  const Display d{v, e.air_mean, e.dentin_mean};
  const float* px = v->GetBufferPointer();
  const auto at = [&](long i, long j, long k) {
    return px[(static_cast<std::size_t>(k) * size[1] + static_cast<std::size_t>(j)) * size[0] + static_cast<std::size_t>(i)];
  };
  // Left: the section along the canal (for each slice, the image row
  // through the path), the slices from the tooth's top to below the apex.
  const long k0 = std::max(0L, static_cast<long>(e.entrance_slice) - static_cast<long>(std::lround(2.0 / sp[2])));
  const long k1 = std::min(static_cast<long>(size[2]) - 1, static_cast<long>(e.apex_slice) + 40);
  const long W1 = static_cast<long>(size[0]), H1 = k1 - k0 + 1;
  // Right: the axial slice half way down, magnified 3 times about the path.
  const SliceSection* mid = nullptr;
  for (const SliceSection& s : e.sections)
    if (mid == nullptr || std::abs(s.z_mm - 0.5 * e.apex_depth_mm) < std::abs(mid->z_mm - 0.5 * e.apex_depth_mm)) mid = &s;
  const long zoom = 3, half = 45;
  const long W2 = mid != nullptr ? (2 * half + 1) * zoom : 0;
  const long W = W1 + 8 + W2, H = std::max(H1, W2);
  using RgbImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  auto img = RgbImage::New();
  RgbImage::RegionType region;
  region.SetSize(RgbImage::SizeType{{static_cast<RgbImage::SizeValueType>(W), static_cast<RgbImage::SizeValueType>(H)}});
  img->SetRegions(region);
  img->Allocate();
  itk::RGBPixel<unsigned char> white;
  white.Fill(255);
  img->FillBuffer(white);
  const auto put = [&](long x, long y, Rgb c) {
    if (x < 0 || y < 0 || x >= W || y >= H) return;
    itk::RGBPixel<unsigned char> p;
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
    img->SetPixel(RgbImage::IndexType{{x, y}}, p);
  };
  const auto grey = [&](long i, long j, long k) {
    const double l = d.level(i, j, k);
    const bool dentin = static_cast<double>(at(i, j, k)) > e.threshold;
    // Dentin above the threshold tinted blue.
    const auto g = static_cast<unsigned char>(std::lround(255.0 * l));
    return dentin ? Rgb{static_cast<unsigned char>(g * 0.75), static_cast<unsigned char>(g * 0.85), g} : Rgb{g, g, g};
  };
  const Rgb red{230, 20, 20}, green{0, 200, 0}, yellow{250, 200, 0};
  for (long k = k0; k <= k1; ++k) {
    const double z = org[2] + sp[2] * static_cast<double>(k) - e.entrance_z_mm;
    const double zc = std::clamp(z, 0.0, e.apex_depth_mm);
    const double y = e.origin_P_mm[1] + polyValue(e.model.h, zc);
    const long j = std::clamp(std::lround((y - org[1]) / sp[1]), 0L, static_cast<long>(size[1]) - 1);
    for (long i = 0; i < W1; ++i) put(i, k - k0, grey(i, j, k));
  }
  for (const SliceSection& s : e.sections) {
    const double y = e.origin_P_mm[1] + polyValue(e.model.h, s.z_mm);
    const long j = std::lround((y - org[1]) / sp[1]);
    for (const auto& c : s.contour)
      if (std::abs(c[1] - j) <= 0) put(c[0], s.slice - k0, red);
  }
  for (long k = e.entrance_slice; k <= e.apex_slice; ++k) {
    const double z = org[2] + sp[2] * static_cast<double>(k) - e.entrance_z_mm;
    const double x = e.origin_P_mm[0] + polyValue(e.model.g, std::min(z, e.apex_depth_mm));
    put(std::lround((x - org[0]) / sp[0]), k - k0, green);
  }
  for (long i = 0; i < 10; ++i) {
    put(i, e.entrance_slice - k0, yellow);
    put(W1 - 1 - i, e.entrance_slice - k0, yellow);
    put(i, e.apex_slice - k0, yellow);
    put(W1 - 1 - i, e.apex_slice - k0, yellow);
  }
  if (mid != nullptr) {
    const long x0 = W1 + 8;
    const long ci = std::lround((mid->cx_mm - org[0]) / sp[0]), cj = std::lround((mid->cy_mm - org[1]) / sp[1]);
    for (long dj = -half; dj <= half; ++dj) {
      for (long di = -half; di <= half; ++di) {
        const long i = ci + di, j = cj + dj;
        if (i < 0 || j < 0 || i >= static_cast<long>(size[0]) || j >= static_cast<long>(size[1])) continue;
        const Rgb c = grey(i, j, mid->slice);
        for (long a = 0; a < zoom; ++a)
          for (long b = 0; b < zoom; ++b) put(x0 + (di + half) * zoom + a, (dj + half) * zoom + b, c);
      }
    }
    for (const auto& c : mid->contour)
      for (long a = 0; a < zoom; ++a)
        for (long b = 0; b < zoom; ++b) put(x0 + (c[0] - ci + half) * zoom + a, (c[1] - cj + half) * zoom + b, red);
    const double px_x = (e.origin_P_mm[0] + polyValue(e.model.g, mid->z_mm) - org[0]) / sp[0];
    const double px_y = (e.origin_P_mm[1] + polyValue(e.model.h, mid->z_mm) - org[1]) / sp[1];
    const long gx = x0 + std::lround((px_x - static_cast<double>(ci) + static_cast<double>(half) + 0.5) * zoom);
    const long gy = std::lround((px_y - static_cast<double>(cj) + static_cast<double>(half) + 0.5) * zoom);
    for (long a = -6; a <= 6; ++a) {
      put(gx + a, gy, green);
      put(gx, gy + a, green);
    }
  }
  auto writer = itk::ImageFileWriter<RgbImage>::New();
  writer->SetFileName(path);
  writer->SetInput(img);
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& ex) {
    throw OutputError(path + ": could not be written (" + std::string(ex.GetDescription()) + ")");
  }
}

namespace {

// The canal below the entrance as a closed, smoothed surface in {P} (mm).
vtkSmartPointer<vtkPolyData> canalSurface(const CanalExtraction& e) {
  const LabelVolume* m = e.canal_mask.GetPointer();
  const auto size = m->GetBufferedRegion().GetSize();
  const auto sp = m->GetSpacing();
  const auto org = m->GetOrigin();
  // The canal's slices with one empty voxel all round, so that the surface closes.
  const long k0 = e.entrance_slice - 1, k1 = e.apex_slice + 1;
  long i0 = static_cast<long>(size[0]), i1 = -1, j0 = static_cast<long>(size[1]), j1 = -1;
  const unsigned short* M = m->GetBufferPointer();
  for (long k = e.entrance_slice; k <= e.apex_slice; ++k)
    for (long j = 0; j < static_cast<long>(size[1]); ++j)
      for (long i = 0; i < static_cast<long>(size[0]); ++i)
        if (M[(static_cast<std::size_t>(k) * size[1] + static_cast<std::size_t>(j)) * size[0] + static_cast<std::size_t>(i)] == 1) {
          i0 = std::min(i0, i);
          i1 = std::max(i1, i);
          j0 = std::min(j0, j);
          j1 = std::max(j1, j);
        }
  i0 -= 1;
  j0 -= 1;
  i1 += 1;
  j1 += 1;
  vtkNew<vtkImageData> image;
  image->SetDimensions(static_cast<int>(i1 - i0 + 1), static_cast<int>(j1 - j0 + 1), static_cast<int>(k1 - k0 + 1));
  image->SetSpacing(sp[0], sp[1], sp[2]);
  image->SetOrigin(org[0] + sp[0] * static_cast<double>(i0) - e.origin_P_mm[0], org[1] + sp[1] * static_cast<double>(j0) - e.origin_P_mm[1],
                   org[2] + sp[2] * static_cast<double>(k0) - e.entrance_z_mm);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  auto* out = static_cast<unsigned char*>(image->GetScalarPointer());
  std::size_t n = 0;
  for (long k = k0; k <= k1; ++k)
    for (long j = j0; j <= j1; ++j)
      for (long i = i0; i <= i1; ++i, ++n) {
        const bool inside = k >= e.entrance_slice && k <= e.apex_slice && i >= 0 && j >= 0 && i < static_cast<long>(size[0]) &&
                            j < static_cast<long>(size[1]) &&
                            M[(static_cast<std::size_t>(k) * size[1] + static_cast<std::size_t>(j)) * size[0] + static_cast<std::size_t>(i)] == 1;
        out[n] = inside ? 1 : 0;
      }
  vtkNew<vtkFlyingEdges3D> mc;
  mc->SetInputData(image);
  mc->SetValue(0, 0.5);
  vtkNew<vtkWindowedSincPolyDataFilter> smooth;
  smooth->SetInputConnection(mc->GetOutputPort());
  smooth->SetNumberOfIterations(15);
  smooth->SetPassBand(0.1);
  smooth->NormalizeCoordinatesOn();
  smooth->BoundarySmoothingOff();
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputConnection(smooth->GetOutputPort());
  normals->AutoOrientNormalsOn();  // outwards: the closed surface lit from outside
  normals->Update();
  vtkSmartPointer<vtkPolyData> surface = normals->GetOutput();
  if (surface->GetNumberOfPolys() == 0) throw CanalError("the canal's surface is empty");
  return surface;
}

vtkSmartPointer<vtkPolyData> centreLine(const CanalExtraction& e) {
  constexpr int kPoints = 200;
  return tools::polyLine(kPoints, [&](int i) {
    const double z = e.apex_depth_mm * i / (kPoints - 1);
    return std::array<double, 3>{polyValue(e.model.g, z), polyValue(e.model.h, z), z};
  });
}

}  // namespace

void writeMesh(const CanalExtraction& e, const std::string& path) {
  refuseExisting(path);
  vtkSmartPointer<vtkPolyData> surface = canalSurface(e);
  int ok = 0;
  if (endsWith(path, ".stl")) {
    vtkNew<vtkSTLWriter> w;
    w->SetFileName(path.c_str());
    w->SetFileTypeToBinary();
    w->SetHeader("dentibot-canal: canal surface in {P}, mm");
    w->SetInputData(surface);
    ok = w->Write() == 1 && w->GetErrorCode() == 0;
  } else if (endsWith(path, ".vtp")) {
    vtkNew<vtkXMLPolyDataWriter> w;
    w->SetFileName(path.c_str());
    w->SetInputData(surface);
    ok = w->Write() == 1 && w->GetErrorCode() == 0;
  } else if (endsWith(path, ".vtk")) {
    vtkNew<vtkPolyDataWriter> w;
    w->SetFileName(path.c_str());
    w->SetHeader("dentibot-canal: canal surface in {P}, mm");
    w->SetInputData(surface);
    ok = w->Write() == 1 && w->GetErrorCode() == 0;
  } else {
    throw CanalError(path + ": a mesh is .stl, .vtp (VTK XML PolyData) or .vtk (legacy PolyData)");
  }
  if (!ok) throw OutputError(path + ": the mesh could not be written");
}

void renderSurfacePng(const CanalExtraction& e, const std::string& path, int width, int height) {
  refuseExisting(path);
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    throw CanalError("--render draws with OpenGL on an X display and none is set (DISPLAY): run it under xvfb-run");
  }
  vtkSmartPointer<vtkPolyData> surface = canalSurface(e);
  vtkNew<vtkPolyDataMapper> surface_mapper;
  surface_mapper->SetInputData(surface);
  surface_mapper->ScalarVisibilityOff();  // the surface's own colour, not the mask's values
  vtkNew<vtkActor> surface_actor;
  surface_actor->SetMapper(surface_mapper);
  surface_actor->GetProperty()->SetColor(0.55, 0.7, 0.95);
  surface_actor->GetProperty()->SetOpacity(0.4);
  surface_actor->GetProperty()->SetAmbient(0.25);
  vtkNew<vtkTubeFilter> tube;
  tube->SetInputData(centreLine(e));
  tube->SetRadius(0.02);
  tube->SetNumberOfSides(12);
  vtkNew<vtkPolyDataMapper> line_mapper;
  line_mapper->SetInputConnection(tube->GetOutputPort());
  line_mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> line_actor;
  line_actor->SetMapper(line_mapper);
  line_actor->GetProperty()->SetColor(0.85, 0.1, 0.1);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  renderer->AddActor(surface_actor);
  renderer->AddActor(line_actor);
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->AddRenderer(renderer);
  // Looking across the plane in which the path bends most, apex down.
  const double ax = std::abs(polyValue(e.model.g, e.apex_depth_mm)), ay = std::abs(polyValue(e.model.h, e.apex_depth_mm));
  vtkCamera* cam = renderer->GetActiveCamera();
  const double zc = 0.5 * e.apex_depth_mm;
  cam->SetFocalPoint(0.5 * polyValue(e.model.g, e.apex_depth_mm), 0.5 * polyValue(e.model.h, e.apex_depth_mm), zc);
  if (ax >= ay) cam->SetPosition(0.0, -40.0, zc);
  else cam->SetPosition(40.0, 0.0, zc);
  cam->SetViewUp(0.0, 0.0, -1.0);
  renderer->ResetCamera();
  cam->Zoom(1.5);
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> png;
  png->SetFileName(path.c_str());
  png->SetInputConnection(grab->GetOutputPort());
  png->Write();
  if (png->GetErrorCode() != 0) throw OutputError(path + ": the render could not be written");
}

}  // namespace dentibot::canal
