#include "render/operators.h"

#include "core/error.h"

#include <array>
#include <utility>

namespace hdrvr {

namespace {
constexpr std::array<std::pair<Operator, const char*>, 7> kOperators{{
    {Operator::Dvr, "dvr"},
    {Operator::SumValue, "sum-value"},
    {Operator::SumGradient, "sum-gradient"},
    {Operator::SumProduct, "sum-product"},
    {Operator::MaxValue, "max-value"},
    {Operator::MaxGradient, "max-gradient"},
    {Operator::MaxProduct, "max-product"},
}};
}  // namespace

OperatorKind kindOf(Operator op) {
    switch (op) {
        case Operator::Dvr: return OperatorKind::Dvr;
        case Operator::SumValue:
        case Operator::SumGradient:
        case Operator::SumProduct: return OperatorKind::Sum;
        default: return OperatorKind::Max;
    }
}

Operand operandOf(Operator op) {
    switch (op) {
        case Operator::SumGradient:
        case Operator::MaxGradient: return Operand::Gradient;
        case Operator::SumProduct:
        case Operator::MaxProduct: return Operand::Product;
        default: return Operand::Value;
    }
}

const char* toString(Operator op) {
    for (const auto& [o, name] : kOperators)
        if (o == op) return name;
    return "?";
}

const char* toString(Operand o) {
    switch (o) {
        case Operand::Value: return "value";
        case Operand::Gradient: return "gradient";
        case Operand::Product: return "product";
    }
    return "?";
}

std::vector<std::string> operatorNames() {
    std::vector<std::string> names;
    for (const auto& [o, name] : kOperators) names.emplace_back(name);
    return names;
}

Operator parseOperator(std::string_view text) {
    std::string valid;
    for (const auto& [o, name] : kOperators) {
        if (text == name) return o;
        valid += valid.empty() ? "" : ", ";
        valid += name;
    }
    throw InputError("operator '" + std::string(text) + "' is unknown; expected one of " + valid);
}

Operand parseOperand(std::string_view text) {
    for (Operand o : {Operand::Value, Operand::Gradient, Operand::Product})
        if (text == toString(o)) return o;
    throw InputError("operand '" + std::string(text) + "' is unknown; expected one of value, gradient, product");
}

}  // namespace hdrvr
