// A VTK polyline of n points, point(i) giving each: the canal's central
// path as dentibot-canal writes it and as the supervision GUI draws it.
#pragma once

#include <array>
#include <functional>

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

namespace dentibot::tools {

vtkSmartPointer<vtkPolyData> polyLine(int n, const std::function<std::array<double, 3>(int)>& point);

}  // namespace dentibot::tools
