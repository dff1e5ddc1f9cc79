/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/exposure_loop.h"
#include "autoexposure/rig_mosaic.h"

namespace autoexposure {

/** One member's frame as it hands it to its rig. */
struct RigFrame {
	std::uint64_t frame = 0;      /**< the member's own frame count */
	std::int64_t timestamp_ns = -1; /**< running time; < 0: none, frames pair by @ref frame */
	std::int64_t period_ns = 0;     /**< the nominal frame period (caps); 0: unknown */
	const ImageView *image = nullptr; /**< nullptr or invalid: the member has no picture this time */
	/** The frame's own record of its settings (the member's, offset included), or nullptr. */
	const ExposureSettings *reported = nullptr;
	const TargetList *targets = nullptr;
	ExposureLimits limits;      /**< the member's limits in force */
	ExposureSettings current;   /**< what the member's camera was last asked for */
	/**
	 * False while the member cannot write its camera yet (not prepared):
	 * its frames pair, but the rig decides nothing for up to
	 * Rig::kReadyWait instants, so that no camera starts later than the others.
	 */
	bool ready = true;
};

/** What a member hears back from its rig. */
struct RigDecision {
	/** Settings the rig has decided on (or started from); 0: none yet. */
	std::uint64_t id = 0;
	ExposureSettings settings;  /**< the rig's, offset 0 */
	ExposureSettings request;   /**< for this member: its offset applied, in its limits */
	ControllerOutput output;    /**< the rig controller's last answer (metric, state, probe) */
	unsigned members = 0;       /**< members taking part (joined and not away) */
	unsigned present = 0;       /**< members in the last instant decided */
	bool partial = false;       /**< the last instant was decided without someone */
	bool limits_empty = false;  /**< the members' limits do not overlap */
	std::uint64_t instants = 0;         /**< instants decided so far */
	std::uint64_t partial_instants = 0; /**< of which without everyone */
	std::uint64_t late_frames = 0;      /**< frames that came after their instant was decided */
	/** Instants not judged because their frames were taken with different settings. */
	std::uint64_t mismatched_instants = 0;
	/** Something to warn of, handed to one member once; empty otherwise. */
	std::string warning;
};

/**
 * Cameras that take every frame with one setting (a stereo pair, a
 * multi-camera head): one ExposureLoop and one controller decide on the
 * frames of one instant of all members, seen as one image (RigMosaic),
 * and every member gets the same settings, shifted by its own
 * exposure offset (EV, on the shutter) for a camera of another
 * sensitivity. The rig never sees GStreamer types; each member calls
 * submit() from its own thread.
 *
 * Pairing: frames whose timestamps lie within half a frame period
 * (frames without timestamps: equal frame numbers) form an instant. An
 * instant is decided once every taking-part member has given its frame;
 * while a member is behind, the instant waits until the others are
 * max_wait_frames() frames further on, and is then decided without it
 * (partial). A member (from its join() on) missing from away_after()
 * instants in a row is taken as away (no longer waited for, warned of
 * once) until it submits again; a frame of an instant already decided is
 * late and dropped, one more than 8 periods behind it starts the pairing
 * afresh (time started again).
 *
 * Limits: the intersection of the members' limits in force, each shifted
 * by its offset; when they do not overlap the first member's alone, with a
 * warning. The controller is the first member's (the lowest id that gave
 * one). A decision made on an instant is handed to each member with its
 * first frame of an instant no member had given when it was made, so all
 * of them write it at the same instant and their cameras take it from the
 * same frame on. An instant whose frames report different settings (a
 * member that joined late, a camera that did not keep a write) is not
 * judged: its metric would mix two settings.
 */
class Rig
{
public:
	using MemberId = unsigned;
	static constexpr unsigned kReadyWait = 30;

	explicit Rig(std::string name);
	const std::string &name() const { return name_; }

	/** A new member; @p controller (not owned, may be nullptr) decides while it is the first. */
	MemberId join(double offset_ev, Controller *controller);
	/** The member is gone (stopped, caps changed, …); @p why goes into the warning. */
	void leave(MemberId id, const std::string &why);
	void set_controller(MemberId id, Controller *controller);
	void set_offset(MemberId id, double offset_ev);

	/** Hands over one frame; answers with the newest decision made before it. */
	RigDecision submit(MemberId id, const RigFrame &frame);

	/** Members joined (away or not). */
	unsigned joined() const;

	void set_max_wait_frames(unsigned frames);
	unsigned max_wait_frames() const { return max_wait_; }
	void set_away_after(unsigned instants);
	unsigned away_after() const { return away_after_; }

	/** The limits the rig decides within (as of the last instant). */
	ExposureLimits limits() const;

private:
	struct Slot {
		RigMosaic copy; /* the view alone: the member's buffer goes away */
		bool ready = true;
		bool has_reported = false;
		ExposureSettings reported;
		TargetList targets;
	};
	struct Instant {
		std::int64_t key = 0;
		bool by_time = false;
		std::int64_t tolerance = 0;
		std::map<MemberId, Slot> slots;
	};
	struct Member {
		double offset_ev = 0.0;
		Controller *controller = nullptr;
		ExposureLimits limits;
		ExposureSettings current;
		unsigned missed = 0; /* instants in a row decided without it */
		bool paired = false; /* had a frame in an instant: late frames are news */
		unsigned unready = 0; /* instants it was not ready for */
		bool away = false;
		std::int64_t last_timestamp = -1;
		std::int64_t period_ns = 0;
	};

	static bool takes_part(const Member &m) { return !m.away; }
	unsigned taking_part() const;
	/* Decides the instants that are complete or waited for long enough. */
	void decide_ready();
	void decide(Instant &instant);
	/* The loop lets go of @p m's controller if it is the one deciding. */
	void drop_lead(const Member &m);
	/* The limits and controller from the members as they are now. */
	void update_members();
	/* The newest decision a frame of instant @p key may take. */
	RigDecision answer(MemberId id, std::int64_t key, bool by_time, std::int64_t tolerance);
	/* Keeps the decision just made, for the frames after @p instant's newest. */
	void record_decision(const Instant &instant);
	void warn(const std::string &text) { warnings_.push_back(text); }
	static double shutter_factor(double offset_ev);

	const std::string name_;
	mutable std::mutex mutex_;
	std::map<MemberId, Member> members_;
	MemberId next_id_ = 0;
	std::deque<Instant> open_; /* by key, oldest first */
	std::map<MemberId, RigMosaic> spare_; /* a decided slot's memory, for the next one */
	bool have_decided_ = false;
	std::int64_t decided_key_ = 0; /* the newest instant decided */
	bool decided_by_time_ = false;
	unsigned max_wait_ = 2;
	unsigned away_after_ = 4;

	ExposureLoop loop_;
	Controller *lead_ = nullptr;
	RigMosaic mosaic_;
	std::uint64_t decision_id_ = 0;
	ExposureSettings settings_;
	ControllerOutput output_;
	unsigned present_ = 0;
	bool partial_ = false;
	bool limits_empty_ = false;
	bool warned_empty_ = false;
	std::uint64_t instants_ = 0;
	std::uint64_t partial_instants_ = 0;
	std::uint64_t late_frames_ = 0;
	bool warned_late_ = false;
	std::uint64_t mismatched_instants_ = 0;
	std::vector<std::string> warnings_;

	/* Decisions not yet for every frame: taken by frames of instants after after_key. */
	struct Decided {
		std::uint64_t id = 0;
		ExposureSettings settings;
		std::int64_t after_key = 0;
		bool by_time = false;
	};
	std::deque<Decided> decided_; /* oldest first */
	Decided settled_;             /* the newest decision every frame may take */
};

/**
 * The rigs of the process by group name: members of one group share one
 * Rig, which lives while a member holds it.
 */
class RigRegistry
{
public:
	static RigRegistry &instance();
	/** The rig of @p group, made on first use; nullptr for an empty name. */
	std::shared_ptr<Rig> rig(const std::string &group);

private:
	std::mutex mutex_;
	std::map<std::string, std::weak_ptr<Rig>> rigs_;
};

} /* namespace autoexposure */
