#pragma once
// The transfer-function editor: the TF's control points drawn over the histogram of the operand
// (log-scaled counts), the vertical axis in JNDs above the chosen display's black (paper §3: TFs are
// specified in perceived levels of *that* display), with the luminance each level gives (cd/m²) on the
// right-hand axis. Points are dragged with the left button; a double-click adds a point, a right-click
// removes one (at least two stay). The a* and b* chroma TFs (paper §3.1.1, −100 … 100) are edited on
// the same canvas when selected as the channel.
// Focus+context: the focus is chosen by value on the histogram (auto_tf.h FocusContextOptions::
// focus_range): with the context budget shown, a left drag where there is no control point spans the
// focus range, and a drag at one of its edges moves that edge. The Otsu suggestion (auto_tf.h
// otsuFocusRange) is drawn as a marker. The budget's label is put where the curve is not.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "hdr/display/display_profile.h"
#include "render/auto_tf.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"
#include <memory>
#include <optional>
#endif

#include <QPainterPath>
#include <QWidget>


namespace hdrvr::viewer {

class TfEditor : public QWidget {
    Q_OBJECT
public:
    enum class Channel { Level, AStar, BStar };
    static constexpr double kChromaRange = 100;  // a*, b* axis: −100 … 100

    explicit TfEditor(QWidget* parent = nullptr);

    void setHistogram(const Histogram& h);
    const Histogram& histogram() const { return histogram_; }
    void setDisplay(std::shared_ptr<const DisplayProfile> profile);
    void setTransferFunction(const TransferFunction& tf);
    const TransferFunction& transferFunction() const { return tf_; }
    void setChannel(Channel c);
    Channel channel() const { return channel_; }
    // Focus+context: draws the context budget (JND) as a band at the bottom of the level axis.
    void setContextBudget(std::optional<double> budgetJnd);
    // The focus range (operand units; drawn and dragged while the budget is shown) and the Otsu
    // suggestion's marker; nullopt: none.
    void setFocusRange(std::optional<ValueRange> range);
    std::optional<ValueRange> focusRange() const { return focusRange_; }
    void setOtsuFocus(std::optional<ValueRange> range);
    // The operand's name and unit for the horizontal axis ("value", "HU": "value (HU)", the ends
    // "−1024 HU"); an empty unit writes the numbers alone.
    void setOperandUnit(const QString& name, const QString& unit);
    // Where the context budget's label is drawn (widget coordinates; empty without a budget): the
    // first of the places beside the budget line, then the plot's corners, that keeps clear of the
    // curve, else above the plot. And the edited curve as drawn (with the runs to the plot's edges).
    QRectF budgetLabelRect() const;
    QPainterPath curvePath() const;

    // Widget coordinates of a point of the current channel (for tests and tooltips).
    QPointF pointPosition(int index) const;
    int pointCount() const;
    // Operand value and channel value at a widget position.
    QPointF toData(QPointF widgetPos) const;
    QPointF toWidget(double x, double y) const;
    QRectF plotRect() const;

signals:
    // The TF changed; dragging = true while a point is being dragged (previews), false when done.
    void edited(bool dragging);
    // The focus range changed by a drag; dragging = true until the button is released.
    void focusRangeEdited(bool dragging);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;
    void mouseReleaseEvent(QMouseEvent*) override;
    void mouseDoubleClickEvent(QMouseEvent*) override;

private:
    PiecewiseLinear* curve();
    const PiecewiseLinear* curve() const;
    double yMin() const;
    double yMax() const;
    int hit(QPointF pos) const;
    QPainterPath curvePath(const PiecewiseLinear& c, double lo, double hi) const;
    QString budgetLabelText() const;
    QRectF otsuLabelRect() const;
    QString axisNumber(double x) const;
    enum class RangeDrag { None, Span, Lo, Hi };

    Histogram histogram_;
    std::shared_ptr<const DisplayProfile> profile_;
    TransferFunction tf_;
    Channel channel_ = Channel::Level;
    std::optional<double> budget_;
    int dragIndex_ = -1;
    std::optional<ValueRange> focusRange_, otsuFocus_;
    RangeDrag rangeDrag_ = RangeDrag::None;
    double rangeAnchor_ = 0;  // the operand value a span drag started at
    bool rangeMoved_ = false;  // the drag changed the range
    QString operandName_ = "operand", operandUnit_;
};

}  // namespace hdrvr::viewer
