#pragma once
// The viewer's look: Qt's Fusion style with a dark palette, as reading-room workstations use (a dark
// surround keeps the observer adapted to the images, not to the chrome).
class QApplication;

namespace hdrvr::viewer {
void applyWorkstationStyle(QApplication& app);
}
