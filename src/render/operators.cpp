#include "render/operators.h"

#include "core/error.h"

namespace hdrvr {

const char* toString(Operand o) {
    switch (o) {
        case Operand::Value: return "value";
        case Operand::Gradient: return "gradient";
        case Operand::Product: return "product";
    }
    throw Error("operand " + std::to_string(static_cast<int>(o)) + " is not one of value, gradient, product");
}

std::vector<std::string> operatorNames() {
    std::vector<std::string> names;
    for (const OperatorInfo& o : kOperators) names.emplace_back(o.name);
    return names;
}

std::string operatorNameList() {
    std::string list;
    for (const OperatorInfo& o : kOperators) {
        list += list.empty() ? "" : ", ";
        list += o.name;
    }
    return list;
}

Operator parseOperator(std::string_view text) {
    for (const OperatorInfo& o : kOperators)
        if (text == o.name) return o.op;
    throw InputError("operator '" + std::string(text) + "' is unknown; expected one of " + operatorNameList());
}

Operand parseOperand(std::string_view text) {
    for (Operand o : {Operand::Value, Operand::Gradient, Operand::Product})
        if (text == toString(o)) return o;
    throw InputError("operand '" + std::string(text) + "' is unknown; expected one of value, gradient, product");
}

}  // namespace hdrvr
