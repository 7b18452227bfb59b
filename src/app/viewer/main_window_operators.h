#pragma once
// The operators' titles in the viewer: the operator table's labels (render/operators.h, whose order is
// the operator box's and the Render menu's) through Qt's translation hook.
#include "render/operators.h"

#include <QCoreApplication>
#include <QString>

namespace hdrvr::viewer {

inline QString operatorTitle(Operator op) { return QCoreApplication::translate("hdrvr::Operator", operatorInfo(op).label); }

}  // namespace hdrvr::viewer
