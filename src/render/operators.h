#pragma once
// The rendering operators of the paper: direct volume rendering (emission–absorption, §3.1) and the
// six order-independent operators of Mora and Ebert (§3.2): sum and max of the data value, of its
// gradient magnitude, and of their product.
//
// kOperators is the one table of them: the CLI's --operator choices and help, the viewer's operator
// box and menu, the presets' and report.json's names, and the tests iterate it. A renderer branches on
// an operator's kind (the march it takes) and its operand (the field it samples), never on the
// operator itself, so an operator of an existing kind and operand is one enum value and one row here.
#include <array>
#include <cstddef>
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

// In the order of kOperators (checked below).
enum class Operator { Dvr, SumValue, SumGradient, SumProduct, MaxValue, MaxGradient, MaxProduct };

// The march a ray takes: emission–absorption (order-dependent), the line integral, the maximum.
enum class OperatorKind { Dvr, Sum, Max };

struct OperatorInfo {
    Operator op;
    const char* name;         // on the command line, in presets, tf.json and report.json: "dvr", "sum-value", …
    const char* label;        // for a GUI's list (UTF-8)
    const char* description;  // one line for help texts
    OperatorKind kind;
    Operand operand;  // the field sampled and the TF's x axis (DVR's TF is over the value)
    // Sum and max do not depend on the order of the samples along the ray (Mora and Ebert); DVR does.
    bool order_independent;
    // Pre-integrated TFs (Engel et al. 2001) apply: DVR and sum integrate the TF along the ray; max
    // takes the TF of one sample (the maximum), so it has nothing to pre-integrate.
    bool preintegrable;
    // Focus+context (a gradient-based context TF under a value focus) applies: DVR and sum over the value.
    bool focus_context;
    // The derived gradient-magnitude field must be computed (operand gradient or product).
    bool needs_gradient;
};

namespace operators_detail {
constexpr OperatorInfo row(Operator op, const char* name, const char* label, const char* description, OperatorKind kind,
                           Operand operand) {
    return {op,
            name,
            label,
            description,
            kind,
            operand,
            kind != OperatorKind::Dvr,
            kind != OperatorKind::Max,
            kind != OperatorKind::Max && operand == Operand::Value,
            operand != Operand::Value};
}
}  // namespace operators_detail

inline constexpr std::array<OperatorInfo, 7> kOperators{{
    operators_detail::row(Operator::Dvr, "dvr", "DVR (emission–absorption)",
                          "direct volume rendering: front-to-back emission and absorption", OperatorKind::Dvr, Operand::Value),
    operators_detail::row(Operator::SumValue, "sum-value", "Sum of value", "line integral of the value's TF (an X-ray-like image)",
                          OperatorKind::Sum, Operand::Value),
    operators_detail::row(Operator::SumGradient, "sum-gradient", "Sum of gradient",
                          "line integral of the gradient magnitude's TF (boundaries)", OperatorKind::Sum, Operand::Gradient),
    operators_detail::row(Operator::SumProduct, "sum-product", "Sum of value × gradient",
                          "line integral of the TF of value × gradient magnitude", OperatorKind::Sum, Operand::Product),
    operators_detail::row(Operator::MaxValue, "max-value", "Max of value (MIP)",
                          "maximum intensity projection: the TF of the largest value on the ray", OperatorKind::Max, Operand::Value),
    operators_detail::row(Operator::MaxGradient, "max-gradient", "Max of gradient",
                          "the TF of the largest gradient magnitude on the ray", OperatorKind::Max, Operand::Gradient),
    operators_detail::row(Operator::MaxProduct, "max-product", "Max of value × gradient",
                          "the TF of the largest value × gradient magnitude on the ray", OperatorKind::Max, Operand::Product),
}};

// The table is indexed by the enum: operatorInfo() is one load, and an enum value without its row
// (or rows out of order) does not compile.
constexpr bool operatorTableInEnumOrder() {
    for (std::size_t i = 0; i < kOperators.size(); ++i)
        if (kOperators[i].op != static_cast<Operator>(i)) return false;
    return true;
}
static_assert(operatorTableInEnumOrder(), "kOperators: one row per Operator, in the enum's order");

// The row of `op`; its position in kOperators (the viewer's combo index) is std::size_t(op).
constexpr const OperatorInfo& operatorInfo(Operator op) { return kOperators[static_cast<std::size_t>(op)]; }
constexpr OperatorKind kindOf(Operator op) { return operatorInfo(op).kind; }
constexpr Operand operandOf(Operator op) { return operatorInfo(op).operand; }
constexpr const char* toString(Operator op) { return operatorInfo(op).name; }
const char* toString(Operand o);     // "value", "gradient", "product"
// Throws InputError naming the text and listing the valid names.
Operator parseOperator(std::string_view text);
Operand parseOperand(std::string_view text);
std::vector<std::string> operatorNames();
// "dvr, sum-value, …": for messages and help texts.
std::string operatorNameList();

}  // namespace hdrvr
