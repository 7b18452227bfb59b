#include "app/viewer/calibration_window.h"

#include "app/viewer/display_image.h"
#include "app/viewer/output_window.h"
#include "app/viewer/pattern_window.h"

#include "hdr/calibration/conformance_plot.h"
#include "core/error.h"
#include "hdr/display/measurements.h"
#include "core/output_set.h"
#include "hdr/io/profile_json.h"

#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QMessageBox>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSpinBox>
#include <QSplitter>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#ifndef HDRVR_VERSION
#define HDRVR_VERSION "unknown"
#endif

namespace hdrvr::viewer {

namespace fs = std::filesystem;

namespace {
enum Column { kDdl = 0, kReading, kDeviation, kStatus, kColumns };
const QColor kBadCell(255, 205, 200);
constexpr int kChartWidth = 560, kChartHeight = 300;

QImage plotImage(const LinePlot& plot) {
    const std::vector<std::uint8_t> rgb = plot.render();
    return QImage(rgb.data(), plot.width(), plot.height(), plot.width() * 3, QImage::Format_RGB888).copy();
}

// A reading as typed: a number in cd/m² (decimal point or comma). nullopt when it is not a number.
std::optional<double> parseReading(const QString& text) {
    QString t = text.trimmed();
    t.replace(',', '.');
    bool ok = false;
    const double v = QLocale::c().toDouble(t, &ok);
    return ok ? std::optional<double>(v) : std::nullopt;
}

// A profile name a file can carry: the display name with anything but letters, digits, '.', '_' and
// '-' replaced by '-'.
QString profileNameOf(const QString& display) {
    QString out;
    for (QChar c : display.trimmed()) out += (c.isLetterOrNumber() || c == '.' || c == '_' || c == '-') ? c : QChar('-');
    while (out.startsWith('.')) out.remove(0, 1);
    return out;
}

QTableWidgetItem* readOnlyItem(const QString& text) {
    auto* it = new QTableWidgetItem(text);
    it->setFlags(it->flags() & ~Qt::ItemIsEditable);
    return it;
}
}  // namespace

CalibrationWindow::CalibrationWindow(std::vector<fs::path> profileFolders, QWidget* parent)
    : QWidget(parent, Qt::Window), folders_(std::move(profileFolders)) {
    setObjectName("calibrationWindow");
    setWindowTitle(tr("Calibrate display — hdrvr"));
    buildUi();
    // The last session's choices (a site calibrates the same kind of display again).
    QSettings set;
    class_->setCurrentIndex(set.value("calibration/class").toString() == "secondary" ? 1 : 0);
    if (const int i = bits_->findData(set.value("calibration/bits", 8).toInt()); i >= 0) bits_->setCurrentIndex(i);
    levels_->setValue(set.value("calibration/levels", 18).toInt());
    ambient_->setValue(set.value("calibration/ambient", 0.0).toDouble());
    rebuildRows();
    refreshHistory();
}

CalibrationWindow::~CalibrationWindow() { delete pattern_; }

void CalibrationWindow::buildUi() {
    auto* top = new QVBoxLayout(this);
    tabs_ = new QTabWidget;
    top->addWidget(tabs_);

    // ---- Session tab: form | readings | chart
    auto* session = new QWidget;
    auto* sessionLayout = new QHBoxLayout(session);
    auto* left = new QVBoxLayout;
    auto* formBox = new QGroupBox(tr("Display"));
    auto* form = new QFormLayout(formBox);
    name_ = new QLineEdit;
    name_->setObjectName("displayName");
    name_->setPlaceholderText(tr("e.g. reading-room-2-left"));
    form->addRow(tr("Name"), name_);
    serial_ = new QLineEdit;
    serial_->setObjectName("serial");
    serial_->setPlaceholderText(tr("optional"));
    form->addRow(tr("Serial"), serial_);
    class_ = new QComboBox;
    class_->setObjectName("displayClass");
    class_->addItem(tr("Primary (diagnostic, ±10 %)"), "primary");
    class_->addItem(tr("Secondary (clinical review, ±20 %)"), "secondary");
    form->addRow(tr("Class"), class_);
    bits_ = new QComboBox;
    bits_->setObjectName("outputBits");
    for (int b : {8, 10, 12}) bits_->addItem(tr("%1 bit (DDL 0–%2)").arg(b).arg((1 << b) - 1), b);
    bits_->setToolTip(tr("The display's driving levels; the GSDF lookup table gets as many input bits"));
    form->addRow(tr("Output bits"), bits_);
    levels_ = new QSpinBox;
    levels_->setObjectName("levelCount");
    levels_->setRange(CharacteristicCurve::kMinReadings, 256);
    levels_->setValue(18);
    levels_->setToolTip(tr("Levels to measure, evenly spread over the DDLs (AAPM TG18-LN: 18)"));
    form->addRow(tr("Levels"), levels_);
    ambient_ = new QDoubleSpinBox;
    ambient_->setObjectName("ambient");
    ambient_->setRange(0, 100);
    ambient_->setDecimals(3);
    ambient_->setSingleStep(0.05);
    ambient_->setSuffix(" cd/m²");
    ambient_->setToolTip(tr("Reflected ambient luminance, measured with the display off (0 for a dark room)"));
    form->addRow(tr("Ambient"), ambient_);
    screen_ = new QComboBox;
    screen_->setObjectName("patternScreen");
    const auto screens = QGuiApplication::screens();
    for (int i = 0; i < screens.size(); ++i)
        screen_->addItem(tr("%1: %2 (%3×%4)").arg(i + 1).arg(screens[i]->name()).arg(screens[i]->geometry().width())
                             .arg(screens[i]->geometry().height()));
    if (QScreen* s = outputScreen(-1)) screen_->setCurrentIndex(int(screens.indexOf(s)));
    form->addRow(tr("Pattern on"), screen_);
    left->addWidget(formBox);

    auto* note = new QLabel(tr("The pattern window is driven with 8 bits on this desktop: for a 10- or 12-bit "
                               "display each DDL is drawn as its nearest 8-bit grey. A medical display driven at "
                               "more bits shows its levels through its own LUT or vendor tool; measure the patch "
                               "there at the DDL listed."));
    note->setWordWrap(true);
    note->setObjectName("eightBitNote");
    left->addWidget(note);

    auto* patternBox = new QGroupBox(tr("Test pattern (TG18-LN style)"));
    auto* patternLayout = new QVBoxLayout(patternBox);
    levelInfo_ = new QLabel;
    levelInfo_->setWordWrap(true);
    patternLayout->addWidget(levelInfo_);
    auto* nav = new QHBoxLayout;
    prev_ = new QPushButton(tr("◀ Previous"));
    prev_->setObjectName("previousLevel");
    prev_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Left));
    next_ = new QPushButton(tr("Next ▶"));
    next_->setObjectName("nextLevel");
    next_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Right));
    show_ = new QPushButton(tr("Show pattern"));
    show_->setObjectName("showPattern");
    show_->setShortcut(QKeySequence(Qt::Key_F11));
    nav->addWidget(prev_);
    nav->addWidget(next_);
    nav->addWidget(show_);
    patternLayout->addLayout(nav);
    left->addWidget(patternBox);

    auto* files = new QHBoxLayout;
    import_ = new QPushButton(tr("Import readings…"));
    import_->setObjectName("importReadings");
    save_ = new QPushButton(tr("Save profile and record"));
    save_->setObjectName("saveCalibration");
    save_->setShortcut(QKeySequence::Save);
    files->addWidget(import_);
    files->addWidget(save_);
    left->addLayout(files);
    status_ = new QLabel;
    status_->setObjectName("calibrationStatus");
    status_->setWordWrap(true);
    status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    left->addWidget(status_);
    left->addStretch(1);
    sessionLayout->addLayout(left, 0);

    table_ = new QTableWidget(0, kColumns);
    table_->setObjectName("readingsTable");
    table_->setHorizontalHeaderLabels({tr("DDL"), tr("Reading (cd/m²)"), tr("Step Δ %"), tr("Check")});
    table_->horizontalHeader()->setStretchLastSection(true);
    table_->verticalHeader()->setVisible(true);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->setMinimumWidth(430);
    sessionLayout->addWidget(table_, 1);

    auto* chart = new QVBoxLayout;
    summary_ = new QLabel;
    summary_->setObjectName("conformanceSummary");
    summary_->setWordWrap(true);
    summary_->setTextFormat(Qt::RichText);
    summary_->setMinimumHeight(5 * summary_->fontMetrics().lineSpacing());
    summary_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    needed_ = new QLabel;
    needed_->setObjectName("readingsNeeded");
    needed_->setWordWrap(true);
    needed_->setMinimumHeight(2 * needed_->fontMetrics().lineSpacing());
    response_ = new QLabel;
    response_->setObjectName("responseChart");
    response_->setMinimumSize(kChartWidth, kChartHeight);
    response_->setAlignment(Qt::AlignCenter);
    deviation_ = new QLabel;
    deviation_->setObjectName("deviationChart");
    deviation_->setMinimumSize(kChartWidth, kChartHeight);
    deviation_->setAlignment(Qt::AlignCenter);
    chart->addWidget(summary_);
    chart->addWidget(needed_);
    chart->addWidget(response_);
    chart->addWidget(deviation_);
    chart->addStretch(1);
    auto* chartPanel = new QWidget;
    chartPanel->setLayout(chart);
    chartPanel->setFixedWidth(kChartWidth + 12);
    sessionLayout->addWidget(chartPanel, 0);
    tabs_->addTab(session, tr("Session"));

    // ---- History tab
    auto* hist = new QWidget;
    auto* histLayout = new QVBoxLayout(hist);
    historyThisDisplay_ = new QCheckBox(tr("Only this display"));
    historyThisDisplay_->setChecked(true);
    historyInfo_ = new QLabel;
    historyInfo_->setWordWrap(true);
    historyInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    history_ = new QTableWidget(0, 9);
    history_->setObjectName("historyTable");
    history_->setHorizontalHeaderLabels({tr("Date (UTC)"), tr("Display"), tr("Serial"), tr("Class"), tr("Result"),
                                         tr("Max Δ %"), tr("Readings"), tr("Profile"), tr("Software")});
    history_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    history_->horizontalHeader()->setStretchLastSection(true);
    history_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    histLayout->addWidget(historyThisDisplay_);
    histLayout->addWidget(history_, 1);
    histLayout->addWidget(historyInfo_);
    tabs_->addTab(hist, tr("History"));

    connect(name_, &QLineEdit::textChanged, this, [this] { refreshHistory(); });
    connect(class_, &QComboBox::currentIndexChanged, this, [this] { reevaluate(); });
    connect(ambient_, &QDoubleSpinBox::valueChanged, this, [this] { reevaluate(); });
    connect(bits_, &QComboBox::currentIndexChanged, this, [this] { rebuildRows(); });
    connect(levels_, &QSpinBox::valueChanged, this, [this] { rebuildRows(); });
    connect(table_, &QTableWidget::itemChanged, this, &CalibrationWindow::onCellEdited);
    connect(table_, &QTableWidget::currentCellChanged, this, [this](int row) {
        if (!updating_ && row >= 0 && row != current_) setCurrentRow(row);
    });
    connect(prev_, &QPushButton::clicked, this, &CalibrationWindow::previous);
    connect(next_, &QPushButton::clicked, this, &CalibrationWindow::next);
    connect(show_, &QPushButton::clicked, this, [this] { showPattern(); });
    connect(import_, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, tr("Import readings"), {},
                                                       tr("Readings (*.csv *.lut *.txt);;All files (*)"));
        if (!f.isEmpty()) importReadings(f);
    });
    connect(save_, &QPushButton::clicked, this, [this] { save(); });
    connect(historyThisDisplay_, &QCheckBox::toggled, this, [this] { refreshHistory(); });
}

// ---- form

void CalibrationWindow::setDisplayName(const QString& n) { name_->setText(n); }
void CalibrationWindow::setSerial(const QString& s) { serial_->setText(s); }
void CalibrationWindow::setDisplayClass(DisplayClass c) { class_->setCurrentIndex(c == DisplayClass::Primary ? 0 : 1); }
void CalibrationWindow::setOutputBits(int bits) {
    const int i = bits_->findData(bits);
    if (i < 0) return showStatus(tr("output bits %1 is not one of 8, 10, 12").arg(bits), true);
    bits_->setCurrentIndex(i);
}
void CalibrationWindow::setLevelCount(int n) { levels_->setValue(n); }
void CalibrationWindow::setAmbient(double cd_m2) { ambient_->setValue(cd_m2); }
int CalibrationWindow::outputBits() const { return bits_->currentData().toInt(); }

std::vector<int> CalibrationWindow::patternDdls() const { return session_->patternDdls(); }

CalibrationSession CalibrationWindow::makeSession() const {
    const QString serial = serial_->text().trimmed();
    return CalibrationSession(name_->text().trimmed().toStdString(),
                              serial.isEmpty() ? std::nullopt : std::optional<std::string>(serial.toStdString()), maxDdl(),
                              {ambient_->value()}, displayClassFromString(class_->currentData().toString().toStdString()),
                              levels_->value());
}

// ---- readings

void CalibrationWindow::rebuildRows() {
    // Keep what was typed at the DDLs the new pattern still has.
    std::map<int, QString> typed;
    for (int r = 0; r < table_->rowCount(); ++r)
        if (auto* it = table_->item(r, kReading); it && !it->text().trimmed().isEmpty())
            typed[table_->item(r, kDdl)->text().toInt()] = it->text();
    const int oldDdl = session_ && current_ < int(session_->patternDdls().size()) ? session_->patternDdls()[current_] : 0;
    session_ = std::make_unique<CalibrationSession>(makeSession());
    const std::vector<int> ddls = session_->patternDdls();  // a copy: session_ is rebuilt on every edit
    updating_ = true;
    table_->setRowCount(int(ddls.size()));
    for (int r = 0; r < int(ddls.size()); ++r) {
        table_->setItem(r, kDdl, readOnlyItem(QString::number(ddls[r])));
        const auto t = typed.find(ddls[r]);
        table_->setItem(r, kReading, new QTableWidgetItem(t == typed.end() ? QString() : t->second));
        table_->setItem(r, kDeviation, readOnlyItem({}));
        table_->setItem(r, kStatus, readOnlyItem({}));
    }
    updating_ = false;
    const auto at = std::lower_bound(ddls.begin(), ddls.end(), oldDdl);
    current_ = at == ddls.end() ? int(ddls.size()) - 1 : int(at - ddls.begin());
    reevaluate();
    const auto dropped = std::count_if(typed.begin(), typed.end(), [&](const auto& t) {
        return !std::binary_search(ddls.begin(), ddls.end(), t.first);
    });
    if (dropped > 0)
        showStatus(tr("%1 reading(s) at DDLs that are not levels of the new pattern (%2 levels, DDL 0–%3) were dropped")
                       .arg(dropped).arg(ddls.size()).arg(maxDdl()),
                   false);
}

void CalibrationWindow::enterReading(int row, const QString& text) {
    if (row < 0 || row >= table_->rowCount()) return;
    table_->item(row, kReading)->setText(text);  // itemChanged → onCellEdited, as typing does
}

QString CalibrationWindow::rowProblem(int row) const {
    return row >= 0 && row < int(problems_.size()) ? problems_[size_t(row)] : QString();
}

void CalibrationWindow::onCellEdited(QTableWidgetItem* item) {
    if (updating_ || !item || item->column() != kReading) return;
    const int row = item->row();
    if (!importedFrom_.isEmpty() && !importedFrom_.endsWith(" (edited)")) importedFrom_ += " (edited)";
    reevaluate();
    // A good reading moves the pattern on to the next level still unmeasured.
    if (!item->text().trimmed().isEmpty() && rowProblem(row).isEmpty()) {
        if (const auto d = session_->nextDdl()) {
            const std::vector<int> ddls = session_->patternDdls();  // a copy: session_ is rebuilt on every edit
            setCurrentRow(int(std::find(ddls.begin(), ddls.end(), *d) - ddls.begin()));
        }
    }
}

void CalibrationWindow::reevaluate() {
    try {
        session_ = std::make_unique<CalibrationSession>(makeSession());
    } catch (const std::exception& e) {
        showStatus(QString::fromStdString(e.what()), true);
        return;
    }
    const std::vector<int> ddls = session_->patternDdls();  // a copy: session_ is rebuilt on every edit
    problems_.assign(ddls.size(), QString());
    for (int r = 0; r < int(ddls.size()); ++r) {
        const QString text = table_->item(r, kReading)->text().trimmed();
        if (text.isEmpty()) continue;
        const auto v = parseReading(text);
        if (!v) {
            problems_[size_t(r)] = tr("'%1' at DDL %2 is not a number; expected a luminance in cd/m²").arg(text).arg(ddls[r]);
            continue;
        }
        try {
            session_->record(ddls[r], {*v});
        } catch (const std::exception& e) {
            problems_[size_t(r)] = QString::fromStdString(e.what());
        }
    }
    for (const auto& issue : session_->issues()) {
        const int r = int(std::find(ddls.begin(), ddls.end(), issue.ddl) - ddls.begin());
        if (problems_[size_t(r)].isEmpty()) problems_[size_t(r)] = QString::fromStdString(issue.message);
    }

    const auto report = session_->conformance();
    updating_ = true;
    int firstProblem = -1;
    for (int r = 0; r < int(ddls.size()); ++r) {
        const QString& p = problems_[size_t(r)];
        const bool empty = table_->item(r, kReading)->text().trimmed().isEmpty();
        auto* reading = table_->item(r, kReading);
        reading->setBackground(p.isEmpty() ? QBrush() : QBrush(kBadCell));
        reading->setToolTip(p);
        auto* status = table_->item(r, kStatus);
        status->setText(!p.isEmpty() ? tr("✗ %1").arg(p) : (empty ? QString() : tr("ok")));
        status->setToolTip(p);
        status->setBackground(p.isEmpty() ? QBrush() : QBrush(kBadCell));
        if (!p.isEmpty() && firstProblem < 0) firstProblem = r;
        QString dev;
        if (report)
            for (const auto& s : report->steps)
                if (int(s.levelHigh) == ddls[r]) dev = tr("%1%2%3").arg(s.deviationPercent > 0 ? "+" : "")
                                                          .arg(s.deviationPercent, 0, 'f', 1).arg(s.pass ? "" : " ✗");
        table_->item(r, kDeviation)->setText(dev);
    }
    updating_ = false;

    // Chart and summary.
    if (report) {
        responseImage_ = plotImage(conformanceResponsePlot(*report, nullptr, kChartWidth, kChartHeight));
        deviationImage_ = plotImage(conformanceDeviationPlot(*report, nullptr, kChartWidth, kChartHeight));
        response_->setPixmap(QPixmap::fromImage(responseImage_));
        deviation_->setPixmap(QPixmap::fromImage(deviationImage_));
    } else {
        responseImage_ = deviationImage_ = QImage();
        response_->setPixmap({});
        deviation_->setPixmap({});
        response_->setText(tr("(the chart appears once DDL 0 and one more level are read)"));
        deviation_->setText({});
    }
    summary_->setText(summaryText());
    needed_->setText(neededText());
    save_->setEnabled(session_->complete() && session_->issues().empty() &&
                      std::all_of(problems_.begin(), problems_.end(), [](const QString& p) { return p.isEmpty(); }));
    if (firstProblem >= 0) showStatus(problems_[size_t(firstProblem)], true);
    else if (status_->property("error").toBool()) showStatus({}, false);
    refreshPattern();
}

std::optional<ConformanceReport> CalibrationWindow::conformance() const { return session_->conformance(); }

QString CalibrationWindow::neededText() const {
    const int total = int(session_->patternDdls().size());
    const int missing = int(session_->unmeasuredDdls().size());
    const int bad = int(std::count_if(problems_.begin(), problems_.end(), [](const QString& p) { return !p.isEmpty(); }));
    QString t;
    if (bad > 0)
        t = tr("%1 flagged reading(s) to correct (see the Check column). ").arg(bad);
    if (const int n = session_->readingsBeforeConformance(); n > 0)
        t += tr("The chart needs %1 more reading(s): DDL 0 (black) and at least one other level. ").arg(n);
    t += missing == 0 ? tr("All %1 levels measured.").arg(total)
                      : tr("%1 of %2 levels measured; %3 still needed before the profile can be saved.")
                            .arg(total - missing).arg(total).arg(missing);
    return t;
}

QString CalibrationWindow::summaryText() const {
    const auto r = session_->conformance();
    if (!r) return session_->issues().empty() ? tr("<b>No conformance yet</b>")
                                              : tr("<b>No conformance</b>: the readings do not increase with DDL");
    const bool partial = !session_->complete();
    QString t;
    if (partial)
        t += tr("<i>Preliminary: DDL 0–%1 read; the JND scale spans the levels read so far.</i><br>")
                 .arg(int(r->steps.back().levelHigh));
    t += tr("<b>%1</b> (%2, ±%3 %): max contrast-response deviation %4 %, %5/%6 steps outside<br>")
             .arg(r->pass ? tr("PASS") : tr("FAIL"), toString(r->displayClass))
             .arg(r->tolerancePercent, 0, 'f', 0)
             .arg(r->maxDeviationPercent, 0, 'f', 1)
             .arg(r->failingSteps)
             .arg(r->steps.size());
    t += tr("L'max/L'min %1 (required ≥ %2: %3) · L'min %4 cd/m², L'max %5 cd/m² · %6 JND steps<br>")
             .arg(r->luminanceRatio, 0, 'f', 0)
             .arg(r->requiredRatio, 0, 'f', 0)
             .arg(r->luminanceRatioPass ? tr("ok") : tr("FAIL"))
             .arg(r->minAtEye.cd_m2, 0, 'g', 3)
             .arg(r->maxAtEye.cd_m2, 0, 'g', 4)
             .arg(r->jndSteps);
    t += tr("ambient %1 cd/m² = %2 × L_min (TG270 ≤ %3: %4; TG18 &lt; %5: %6)")
             .arg(r->ambient.cd_m2, 0, 'g', 3)
             .arg(r->ambientToBlack, 0, 'f', 2)
             .arg(kAmbientToBlackLimit, 0, 'f', 2)
             .arg(r->ambientPass ? tr("ok") : tr("FAIL"))
             .arg(kAmbientToBlackTg18, 0, 'f', 2)
             .arg(r->ambientTg18Ok ? tr("ok") : tr("advice not met"));
    return t;
}

bool CalibrationWindow::importReadings(const QString& file) {
    MeasurementSet m;
    try {
        m = readMeasurements(file.toStdString());
    } catch (const std::exception& e) {
        lastError_ = QString::fromStdString(e.what());
        showStatus(lastError_, true);
        return false;
    }
    const int bits = bitsOfMaxDdl(m.maxDdl);
    if (bits_->findData(bits) < 0 || (1 << bits) - 1 != m.maxDdl) {
        lastError_ = tr("%1: maximum DDL %2 is not that of an 8-, 10- or 12-bit display (255, 1023, 4095)")
                         .arg(file).arg(m.maxDdl);
        showStatus(lastError_, true);
        return false;
    }
    // The readings' DDLs as the pattern when they are a TG18 level list (TG18-LN's 18, or every DDL).
    std::vector<int> ddls;
    for (const auto& r : m.readings) ddls.push_back(r.ddl);
    const bool asPattern = int(ddls.size()) >= levels_->minimum() && int(ddls.size()) <= levels_->maximum() &&
                           tg18LuminanceLevels(m.maxDdl, int(ddls.size())) == ddls;
    // The file replaces what was typed.
    updating_ = true;
    for (int r = 0; r < table_->rowCount(); ++r) table_->item(r, kReading)->setText({});
    updating_ = false;
    bits_->setCurrentIndex(bits_->findData(bits));
    if (asPattern) levels_->setValue(int(ddls.size()));
    if (m.ambient_cd_m2) ambient_->setValue(*m.ambient_cd_m2);
    rebuildRows();
    int used = 0;
    updating_ = true;
    const std::vector<int> pattern = session_->patternDdls();
    for (const auto& r : m.readings) {
        const auto it = std::find(pattern.begin(), pattern.end(), r.ddl);
        if (it == pattern.end()) continue;
        table_->item(int(it - pattern.begin()), kReading)->setText(QString::number(r.emitted.cd_m2, 'g', 10));
        ++used;
    }
    updating_ = false;
    importedFrom_ = QFileInfo(file).fileName();
    reevaluate();
    const int skipped = int(m.readings.size()) - used;
    showStatus(tr("Imported %1 reading(s) from %2%3").arg(used).arg(importedFrom_)
                   .arg(skipped ? tr("; %1 at DDLs that are not pattern levels were left out").arg(skipped) : QString()),
               false);
    lastError_.clear();
    return true;
}

// ---- pattern

void CalibrationWindow::setCurrentRow(int row) {
    const int n = int(session_->patternDdls().size());
    current_ = std::clamp(row, 0, n - 1);
    updating_ = true;
    table_->setCurrentCell(current_, kReading);
    updating_ = false;
    refreshPattern();
}

void CalibrationWindow::next() { setCurrentRow(current_ + 1); }
void CalibrationWindow::previous() { setCurrentRow(current_ - 1); }

void CalibrationWindow::refreshPattern() {
    const std::vector<int> ddls = session_->patternDdls();  // a copy: session_ is rebuilt on every edit
    current_ = std::clamp(current_, 0, int(ddls.size()) - 1);
    const int ddl = ddls[size_t(current_)];
    QString info = tr("Step %1 of %2: DDL %3 of 0–%4").arg(current_ + 1).arg(ddls.size()).arg(ddl).arg(maxDdl());
    prev_->setEnabled(current_ > 0);
    next_->setEnabled(current_ + 1 < int(ddls.size()));
    if (pattern_) pattern_->setLevel(ddl, maxDdl(), current_ + 1, int(ddls.size()));
    // The pattern window knows its screen: the DDL as it is where the screen has the bits.
    if (maxDdl() != 255)
        info += pattern_ && pattern_->exact() ? tr(" — drawn exactly")
                                              : tr(" — drawn here as 8-bit grey %1").arg(nearestGrey8(ddl, maxDdl()));
    levelInfo_->setText(info);
    if (pattern_) {
        const QString text = table_->item(current_, kReading)->text().trimmed();
        const QString problem = rowProblem(current_);
        pattern_->setNote(!problem.isEmpty() ? tr("✗ %1").arg(problem)
                                             : (text.isEmpty() ? QString() : tr("read %1 cd/m²").arg(text)));
    }
}

PatternWindow* CalibrationWindow::showPattern(int screenIndex) {
    if (!pattern_) {
        pattern_ = new PatternWindow;
        connect(pattern_, &PatternWindow::nextRequested, this, &CalibrationWindow::next);
        connect(pattern_, &PatternWindow::previousRequested, this, &CalibrationWindow::previous);
        connect(pattern_, &PatternWindow::readingTyped, this, [this](const QString& t) { enterReading(current_, t); });
    }
    refreshPattern();
    pattern_->showOn(outputScreen(screenIndex >= 0 ? screenIndex : screen_->currentIndex()));
    return pattern_;
}

// ---- save and history

QString CalibrationWindow::historyFolder() {
    if (const QByteArray env = qgetenv("HDRVR_CALIBRATION_HISTORY"); !env.isEmpty()) return QString::fromLocal8Bit(env);
    const QString set = QSettings().value("calibration/historyFolder").toString();
    if (!set.isEmpty()) return set;
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/calibration-history";
}

QString CalibrationWindow::historyFile() const { return historyFolder() + "/qa_history.jsonl"; }

std::optional<fs::path> CalibrationWindow::profileFolder() const {
    for (const auto& f : folders_) {
        std::error_code ec;
        fs::create_directories(f, ec);
        if (!ec && fs::is_directory(f, ec) && QFileInfo(QString::fromStdString(f.string())).isWritable()) return f;
    }
    return std::nullopt;
}

QString CalibrationWindow::save() {
    lastError_.clear();
    const QString name = profileNameOf(name_->text());
    if (name.isEmpty()) {
        lastError_ = tr("the display name is empty; enter the display's name (it names the profile)");
        showStatus(lastError_, true);
        return {};
    }
    const auto bad = std::find_if(problems_.begin(), problems_.end(), [](const QString& p) { return !p.isEmpty(); });
    if (bad != problems_.end()) {
        lastError_ = tr("not saved: %1").arg(*bad);
        showStatus(lastError_, true);
        return {};
    }
    const auto folder = profileFolder();
    if (!folder) {
        QStringList tried;
        for (const auto& f : folders_) tried << QString::fromStdString(f.string());
        lastError_ = tr("no profile folder can be written (tried %1)").arg(tried.join(", "));
        showStatus(lastError_, true);
        return {};
    }
    QString stem = name;
    const auto fileOf = [&](const QString& s) { return QString::fromStdString((*folder / (s.toStdString() + ".json")).string()); };
    const auto freeName = [&] {
        for (int k = 2;; ++k)
            if (!QFileInfo::exists(fileOf(name + "-" + QString::number(k)))) return name + "-" + QString::number(k);
    };
    if (QFileInfo::exists(fileOf(stem))) {
        ExistingFile choice = existing_;
        if (choice == ExistingFile::Ask) {
            QMessageBox box(QMessageBox::Question, tr("Profile exists"),
                            tr("%1 exists already. Overwrite it, or save this calibration as '%2'?").arg(fileOf(stem), freeName()),
                            QMessageBox::Cancel, this);
            auto* overwrite = box.addButton(tr("Overwrite"), QMessageBox::DestructiveRole);
            auto* rename = box.addButton(tr("Save as '%1'").arg(freeName()), QMessageBox::AcceptRole);
            box.setDefaultButton(rename);
            box.exec();
            if (box.clickedButton() == overwrite) choice = ExistingFile::Overwrite;
            else if (box.clickedButton() == rename) choice = ExistingFile::NewName;
            else {
                lastError_ = tr("not saved: %1 exists").arg(fileOf(stem));
                showStatus(lastError_, true);
                return {};
            }
        }
        if (choice == ExistingFile::NewName) stem = freeName();
    }
    const QString file = fileOf(stem);
    try {
        auto out = session_->finish(outputBits(), stem.toStdString(), utcTimestamp());
        writeFileAtomically(file.toStdString(), displayProfileToJson(out.profile));
        out.record.profile = file.toStdString();
        out.record.measurements = importedFrom_.toStdString();
        out.record.software = "hdrvr-viewer " HDRVR_VERSION;
        appendSessionRecord(historyFile().toStdString(), out.record);
        showStatus(tr("Saved profile '%1' to %2 (%3, max deviation %4 %; through the %5-bit LUT %6 %) and the session "
                      "record to %7")
                       .arg(stem, file, out.assessment.measured.pass ? tr("PASS") : tr("FAIL"))
                       .arg(out.assessment.measured.maxDeviationPercent, 0, 'f', 1)
                       .arg(outputBits())
                       .arg(out.assessment.predicted.maxDeviationPercent, 0, 'f', 1)
                       .arg(historyFile()),
                   false);
    } catch (const std::exception& e) {
        lastError_ = QString::fromStdString(e.what());
        showStatus(lastError_, true);
        return {};
    }
    refreshHistory();
    emit profileSaved(stem, file);
    return file;
}

void CalibrationWindow::refreshHistory() {
    SessionHistory h;
    try {
        h = readSessionHistory(historyFile().toStdString());
    } catch (const std::exception& e) {
        historyInfo_->setText(QString::fromStdString(e.what()));
        return;
    }
    const std::string display = name_->text().trimmed().toStdString();
    const bool filter = historyThisDisplay_->isChecked() && !display.empty();
    history_->setRowCount(0);
    for (auto it = h.entries.rbegin(); it != h.entries.rend(); ++it) {  // newest first
        if (filter && it->displayName != display) continue;
        const int r = history_->rowCount();
        history_->insertRow(r);
        const QStringList cells{QString::fromStdString(it->date),
                                QString::fromStdString(it->displayName),
                                it->serial ? QString::fromStdString(*it->serial) : QString(),
                                QString::fromStdString(it->displayClass),
                                it->pass ? (*it->pass ? tr("PASS") : tr("FAIL")) : QString(),
                                it->maxDeviationPercent ? QString::number(*it->maxDeviationPercent, 'f', 1) : QString(),
                                QString::number(it->readings.size()),
                                QString::fromStdString(it->profile),
                                QString::fromStdString(it->software)};
        for (int c = 0; c < cells.size(); ++c) history_->setItem(r, c, new QTableWidgetItem(cells[c]));
    }
    QString info = tr("%1 session(s)%2 in %3").arg(history_->rowCount())
                       .arg(filter ? tr(" of '%1'").arg(QString::fromStdString(display)) : QString())
                       .arg(historyFile());
    for (const auto& p : h.problems) info += "\n" + QString::fromStdString(p);
    historyInfo_->setText(info);
}

void CalibrationWindow::showStatus(const QString& text, bool error) {
    status_->setText(text);
    status_->setProperty("error", error);
    status_->setStyleSheet(error ? "color: #b00020;" : QString());
}

void CalibrationWindow::closeEvent(QCloseEvent* e) {
    QSettings set;
    set.setValue("calibration/class", class_->currentData().toString());
    set.setValue("calibration/bits", outputBits());
    set.setValue("calibration/levels", levels_->value());
    set.setValue("calibration/ambient", ambient_->value());
    if (pattern_) pattern_->close();
    QWidget::closeEvent(e);
}

}  // namespace hdrvr::viewer
