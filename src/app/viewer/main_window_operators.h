#pragma once
// The operators the viewer offers, in the order of its operator box and Render menu, and their titles.
#include "render/operators.h"

#include <QObject>
#include <QString>

namespace hdrvr::viewer {

const Operator kOperators[] = {Operator::Dvr,      Operator::SumValue, Operator::SumGradient, Operator::SumProduct,
                               Operator::MaxValue, Operator::MaxGradient, Operator::MaxProduct};

inline QString operatorTitle(Operator op) {
    switch (op) {
    case Operator::Dvr: return QObject::tr("DVR (emission–absorption)");
    case Operator::SumValue: return QObject::tr("Sum of value");
    case Operator::SumGradient: return QObject::tr("Sum of gradient");
    case Operator::SumProduct: return QObject::tr("Sum of value × gradient");
    case Operator::MaxValue: return QObject::tr("Max of value (MIP)");
    case Operator::MaxGradient: return QObject::tr("Max of gradient");
    case Operator::MaxProduct: return QObject::tr("Max of value × gradient");
    }
    return {};
}

}  // namespace hdrvr::viewer
