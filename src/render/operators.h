#pragma once
// The rendering operators of the paper: direct volume rendering (emission–absorption, §3.1) and the
// six order-independent operators of Mora and Ebert (§3.2): sum and max of the data value, of its
// gradient magnitude, and of their product.
#include <string>
#include <string_view>
#include <vector>

namespace hdrvr {

// What a transfer function's x axis means.
enum class Operand {
    Value,     // the volume's value (HU or raw units)
    Gradient,  // gradient magnitude, value units per mm
    Product,   // (value − the volume's lowest non-padding value) × gradient magnitude; ≥ 0
};

enum class Operator { Dvr, SumValue, SumGradient, SumProduct, MaxValue, MaxGradient, MaxProduct };

enum class OperatorKind { Dvr, Sum, Max };

OperatorKind kindOf(Operator op);
Operand operandOf(Operator op);  // DVR's TF is over the value
const char* toString(Operator op);   // "dvr", "sum-value", … as on the command line
const char* toString(Operand o);     // "value", "gradient", "product"
// Throws InputError naming the text and listing the valid names.
Operator parseOperator(std::string_view text);
Operand parseOperand(std::string_view text);
std::vector<std::string> operatorNames();

}  // namespace hdrvr
