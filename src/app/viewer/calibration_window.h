#pragma once
// Tools → Calibrate display…: an interactive display calibration session. The form names the
// display (name, optional serial), its class (primary ±10 % / secondary ±20 %), its output bits
// (8, 10 or 12: DDL 0 … 2^n − 1, and the GSDF LUT's input bits), the number of TG18-LN levels to
// measure and the reflected ambient luminance. A full-screen TG18-LN pattern (pattern_window.h) shows
// each level on the chosen screen; the readings go into the table (typed there or on the pattern
// window, or imported from a CSV / DCMTK .lut file through hdr/measurements.h), each validated as
// it comes in. The conformance chart and summary (hdr/conformance.h through hdr/calibration.h
// CalibrationSession, plots from hdr/conformance_plot.h) update with every reading. Save writes the
// calibrated profile into the viewer's profile folders and appends the session record to the site's
// QA history (calibration-history/qa_history.jsonl under the application data folder), which the
// History tab lists per display.
//
// All arithmetic is the library's: this window parses, lays out and paints.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "hdr/calibration/calibration.h"
#include "hdr/io/calibration_json.h"
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>
#endif

#include <QImage>
#include <QString>
#include <QWidget>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;
class QTabWidget;
class QTableWidget;
class QTableWidgetItem;

namespace hdrvr::viewer {

class PatternWindow;

class CalibrationWindow : public QWidget {
    Q_OBJECT
public:
    // `profileFolders`: where a saved profile goes — the first that exists or can be created and is
    // writable (the viewer passes its ProfileLibrary's folders, so the profile becomes selectable).
    explicit CalibrationWindow(std::vector<std::filesystem::path> profileFolders, QWidget* parent = nullptr);
    ~CalibrationWindow() override;

    // The form (the same setters the widgets drive).
    void setDisplayName(const QString& name);
    void setSerial(const QString& serial);
    void setDisplayClass(DisplayClass c);
    void setOutputBits(int bits);  // 8, 10 or 12
    void setLevelCount(int levels);
    void setAmbient(double cd_m2);
    int outputBits() const;
    int maxDdl() const { return (1 << outputBits()) - 1; }

    // Readings: row i of the table is the pattern level patternDdls()[i].
    std::vector<int> patternDdls() const;
    QTableWidget* readingsTable() const { return table_; }
    // Puts `text` into the row's reading cell, as typing it there does (an empty text clears it).
    void enterReading(int row, const QString& text);
    // Why the row's reading is not used (empty when it is fine or empty).
    QString rowProblem(int row) const;
    // Reads a CSV or .lut file (hdr/measurements.h) into the table; false with lastError() naming
    // the file and line when the file is refused.
    bool importReadings(const QString& file);

    // The level the pattern shows.
    int currentRow() const { return current_; }
    void setCurrentRow(int row);
    void next();
    void previous();
    // Shows the pattern full screen on screen `screenIndex` (−1: the one chosen in the form).
    PatternWindow* showPattern(int screenIndex = -1);
    PatternWindow* patternWindow() const { return pattern_; }

    // The chart's state: nullopt until enough readings exist (neededText says how many).
    std::optional<ConformanceReport> conformance() const;
    QString summaryText() const;
    QString neededText() const;
    QImage responseChart() const { return responseImage_; }
    QImage deviationChart() const { return deviationImage_; }

    // Save: the profile (NAME.json from the display name) and the session record. When NAME.json
    // exists already: Ask (a dialog: overwrite, save under a new name, or cancel), NewName (NAME-2,
    // NAME-3 … without asking) or Overwrite.
    enum class ExistingFile { Ask, NewName, Overwrite };
    void setExistingFilePolicy(ExistingFile p) { existing_ = p; }
    // The profile file written, or empty (lastError() says why).
    QString save();
    QString lastError() const { return lastError_; }

    // The QA history: $HDRVR_CALIBRATION_HISTORY, else the setting calibration/historyFolder, else
    // QStandardPaths::AppDataLocation + "/calibration-history"; the file is qa_history.jsonl there.
    static QString historyFolder();
    QString historyFile() const;
    void refreshHistory();
    QTableWidget* historyTable() const { return history_; }
    QTabWidget* tabs() const { return tabs_; }

signals:
    // A profile was written: its name (the file's stem, as the profile library lists it) and file.
    void profileSaved(QString name, QString file);

protected:
    void closeEvent(QCloseEvent*) override;

private:
    void buildUi();
    void rebuildRows();   // after bits or levels change: rows for the new pattern, readings kept
    void reevaluate();    // validate every row, rebuild the session, redraw chart and summary
    void onCellEdited(QTableWidgetItem* item);
    void refreshPattern();
    void showStatus(const QString& text, bool error);
    std::optional<std::filesystem::path> profileFolder() const;
    CalibrationSession makeSession() const;

    std::vector<std::filesystem::path> folders_;
    std::unique_ptr<CalibrationSession> session_;
    std::vector<QString> problems_;  // per row
    int current_ = 0;
    bool updating_ = false;
    ExistingFile existing_ = ExistingFile::Ask;
    QString lastError_, importedFrom_;
    QImage responseImage_, deviationImage_;

    QTabWidget* tabs_ = nullptr;
    QLineEdit *name_ = nullptr, *serial_ = nullptr;
    QComboBox *class_ = nullptr, *bits_ = nullptr, *screen_ = nullptr;
    QSpinBox* levels_ = nullptr;
    QDoubleSpinBox* ambient_ = nullptr;
    QTableWidget* table_ = nullptr;
    QLabel *summary_ = nullptr, *needed_ = nullptr, *response_ = nullptr, *deviation_ = nullptr, *status_ = nullptr,
           *levelInfo_ = nullptr, *historyInfo_ = nullptr;
    QPushButton *prev_ = nullptr, *next_ = nullptr, *show_ = nullptr, *import_ = nullptr, *save_ = nullptr;
    QCheckBox* historyThisDisplay_ = nullptr;
    QTableWidget* history_ = nullptr;
    PatternWindow* pattern_ = nullptr;
};

}  // namespace hdrvr::viewer
