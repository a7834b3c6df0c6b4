#include "vtk_polyline.h"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyLine.h>

namespace dentibot::tools {

vtkSmartPointer<vtkPolyData> polyLine(int n, const std::function<std::array<double, 3>(int)>& point) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkPolyLine> line;
  line->GetPointIds()->SetNumberOfIds(n);
  for (int i = 0; i < n; ++i) {
    const std::array<double, 3> p = point(i);
    points->InsertNextPoint(p[0], p[1], p[2]);
    line->GetPointIds()->SetId(i, i);
  }
  vtkNew<vtkCellArray> cells;
  cells->InsertNextCell(line);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(cells);
  return poly;
}

}  // namespace dentibot::tools
