// The question page: "Play both" starts both videos from 0 and keeps them in step; the
// answer form carries the seconds this page was open. No other file, no other server.
(function () {
  "use strict";
  var left = document.getElementById("video-left");
  var right = document.getElementById("video-right");
  var button = document.getElementById("play-both");
  var note = document.getElementById("sync-note");
  var form = document.getElementById("answer-form");
  var opened = performance.now();
  var MAX_DRIFT_S = 0.08; // larger gaps between the two videos are closed by a seek
  var synced = false;
  var sent = false;

  function whenReady(video) {
    // Seeking before the metadata is loaded never fires "seeked".
    if (video.readyState >= 1) return Promise.resolve();
    return new Promise(function (resolve) {
      video.addEventListener("loadedmetadata", resolve, { once: true });
    });
  }

  function seekToStart(video) {
    return whenReady(video).then(function () {
      if (video.currentTime === 0) return undefined;
      return new Promise(function (resolve) {
        video.addEventListener("seeked", resolve, { once: true });
        video.currentTime = 0;
      });
    });
  }

  function playBoth() {
    synced = false;
    left.pause();
    right.pause();
    note.textContent = "";
    return Promise.all([seekToStart(left), seekToStart(right)])
      .then(function () {
        synced = true;
        return Promise.all([left.play(), right.play()]);
      })
      .catch(function (err) {
        synced = false;
        note.textContent = "The videos could not be played (" + err.name + ").";
      });
  }

  function keepInStep() {
    if (!synced || left.paused || right.paused || left.ended || right.ended) return;
    if (Math.abs(right.currentTime - left.currentTime) > MAX_DRIFT_S) {
      right.currentTime = left.currentTime;
    }
  }

  function pauseTogether(video, other) {
    video.addEventListener("pause", function () {
      if (synced && !video.ended) {
        synced = false;
        other.pause();
      }
    });
  }

  if (left && right && button) {
    button.addEventListener("click", playBoth);
    left.addEventListener("timeupdate", keepInStep);
    pauseTogether(left, right);
    pauseTogether(right, left);
  }

  if (form) {
    form.addEventListener("submit", function (event) {
      if (sent) {
        event.preventDefault();
        return;
      }
      sent = true;
      form.elements.client_seconds.value = ((performance.now() - opened) / 1000).toFixed(3);
      form.classList.add("sent");
    });
  }
})();
